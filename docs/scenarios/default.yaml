# vmcs scenario; units in the key names (_m metres, _s seconds, _mps m/s)
seed: 1  # every random draw derives from this
scheme: vmcs  # control scheme
world:
  size_m: [100, 100, 50]  # box extent x, y, z
  boundary: clamp  # a move leaving the box stops at its wall
  map: ~  # OctoMap .bt/.ot; empty = open space
  unknown: occupied  # never-observed cells count as
  placement_clearance_m: 1  # starts/targets this far from obstacles
uvs:
  count: 10  # |N|
  max_speed_mps: 20  # V_max
  capacity: 1720  # C_max, load units
  start_radius_m: 13.1  # UVs start in this ball around the gateway
  start_spacing_m: 1  # minimum start distance between UVs
  body_radius_m: 0.5
mission:
  schedule: batch  # batch | continuous
  targets: 5  # |M| (batch)
  interval_s: 0.5  # between targets (continuous)
  load_min: 100  # R_k ~ U(load_min, load_max)
  load_max: 500
  spawn_time_s: 2  # targets appear at
  pickup_distance_m: 11.7
  transfer_rate: 100  # load units/s
  station_distance_m: 6.75
  target_margin_m: 2  # targets this far inside the box
  target_broadcast_range_m: unlimited  # UVs hear targets within this range
  completion: delivered  # delivered | targets_empty
  gateway_m: center
  station_m: gateway
network:
  range_m: 30  # D_n = W_max
  delay:
    model: bianchi  # centralized command delay t_onehop: none | fixed | bianchi (802.11 DCF)
    one_hop_s: 0.01  # t_onehop for model fixed
    contenders: 0  # stations on the channel; 0 = UVs + station
    cw_min: 32  # Bianchi 2000, Table II
    max_backoff_stage: 3
    slot_s: 5e-05
    sifs_s: 2.8e-05
    difs_s: 0.000128
    bit_rate_bps: 1e+06
    payload_bits: 8184
time:
  step_s: 0.01  # tau
  timeout_s: 60
  sample_interval_s: 0.1  # timeseries.csv rows
  uv_sample_interval_s: 0.1  # uvs.csv rows
sensor:
  enabled: true  # ray-cast obstacle sensing (maps only)
  pattern: sphere  # grid | sphere
  horizontal_rays: 16
  vertical_rays: 4
  fov_horizontal_deg: 360
  fov_vertical_deg: 90
  range_m: 0  # 0 = D_c
  rate_hz: 20  # scans per second per UV
  noise_std_m: 0  # Gaussian range noise
  reference_rays: 64  # total hit weight of a surface filling the view
routes:
  planner: RRTConnect  # scheme centralized-ompl: OMPL planner
  time_budget_s: 0.2  # planning time per route
  simplify: true
  planning_time_as_delay: false  # wall-clock: not reproducible when on
  params:
    {}
vmcs:
  collision_range_m: 16.2  # D_c (eq. 3)
  collision_range_per_comm_range: 0  # > 0: D_c = this x network.range_m (collision_range_m is then derived)
  mission_range_m: 60.3  # D_m (eq. 5)
  gain_collision: 160  # G_c (eq. 2)
  gain_mission: 1.59  # G_m
  gain_network: 10.4  # G_n
  load_threshold_fraction: 0.925  # C_thresh / C_max (eq. 6)
  station_exponent_cap: 6.18  # cap of C_i - C_thresh in exp()
  collision_min_distance_m: 0.001  # eq. 3 floor at zero distance
  max_next_hops: 2  # |H| limit
  gateway_reconnect_probability: 0.05  # per loop
  max_hop_count: 64  # cap of c
  strain_ratio: 0.804  # kappa in Alg. 1 line 4
  return_when_idle: true  # idle loaded UVs head home
  full_ignores_targets: true  # a full UV is not attracted by targets
  mappings: []  # non-movement mappings besides move: tx_power
  tx_power:
    min_dbm: 0
    max_dbm: 20
    saturation: 20  # |A| giving max_dbm
