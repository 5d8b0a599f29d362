# vmcs scenario; units in the key names (_m metres, _s seconds, _mps m/s) or in [ ]
seed: 1  # every random draw derives from this (at most 2^63 - 1)
scheme: vmcs  # control scheme (vmcs run --help lists them)
world:
  size_m: [100, 100, 50]  # box extent x, y, z of open space, [0, size_m] (with bounds_m or a map: their extent)
  bounds_m: auto  # world box corners, world frame; auto = the map's known bounds ([0, size_m] in open space)
  boundary: clamp  # a move leaving the box stops at its wall
  map: ~  # OctoMap .bt/.ot, relative to the scenario file; ~ = open space; positions are in its frame
  unknown: occupied  # never-observed map cells count as
  placement_clearance_m: 1  # gateway, station, starts and targets this far from obstacles (beyond the body radius)
  on_collision: count  # count: collisions are counted, the UV flies on; crash: a UV that hits an obstacle or touches another UV fails there (stops, its load lost)
  sensing_map: false  # build occupancy from the UVs' ray scans: a map per UV and the station's (needs a map and sensor)
  sensing_prior: ~  # map the sensed maps start from (.bt/.ot); ~ = all unknown
  sensing_resolution_m: 0  # voxel edge of the sensed maps; 0 = the world map's
  sensing_rate_hz: 2  # scans per second per UV inserted into the sensed maps (at most sensor.rate_hz)
uvs:
  count: 10  # |N|, number of UVs
  max_speed_mps: 20  # V_max: no UV moves faster
  capacity: 1720  # C_max [load units]
  start_radius_m: 13.1  # UVs start in this ball around the gateway
  start_spacing_m: 1  # minimum start distance between UVs
  body_radius_m: 0.5  # UV body radius (collisions, clearance)
mission:
  schedule: batch  # batch: |M| targets at spawn_time_s; continuous: one every interval_s
  targets: 5  # |M| (batch)
  interval_s: 0.5  # between targets (continuous)
  load_min: 100  # R_k ~ U(load_min, load_max) [load units]
  load_max: 500  # upper end of the target load [load units]
  spawn_time_s: 2  # targets appear from this time on
  pickup_distance_m: 11.7  # a UV this close to a target loads from it
  transfer_rate: 100  # loading rate at a target (Sec. V) [load units/s]
  station_distance_m: 6.75  # a UV this close to the station unloads at once
  target_margin_m: 2  # targets are drawn this far inside the box
  target_broadcast_range_m: unlimited  # UVs hear a target within this range
  completion: delivered  # when the mission counts as completed
  gateway_m: center  # gateway position; center = the box centre
  station_m: gateway  # unloading station; gateway = at the gateway
network:
  range_m: 30  # D_n = W_max: two nodes can be linked only if closer
  link_model: disk  # disk: in range is linked (the paper); line_of_sight: and no wall between; multi_wall: COST 231 loss per wall against the free-space budget at range_m
  unknown_blocks_radio: false  # never-observed map cells obstruct links too
  wall_loss_db: 6.9  # multi_wall: loss per wall crossed (COST 231 at 1.8 GHz: 3.4 light, 6.9 heavy) [dB]
  link_update_interval_s: 0.1  # each pair's link (a segment walk through the map) is recomputed at most this often
  delay:
    model: bianchi  # centralized command delay t_onehop: none, fixed or bianchi (802.11 DCF)
    one_hop_s: 0.01  # t_onehop for model fixed
    contenders: 0  # stations on the channel; 0 = UVs + station
    cw_min: 32  # W, minimum contention window (Bianchi 2000, Table II) [slots]
    max_backoff_stage: 3  # m: CW_max = 2^m W
    slot_s: 5e-05  # sigma, slot time
    sifs_s: 2.8e-05  # SIFS
    difs_s: 0.000128  # DIFS
    bit_rate_bps: 1e+06  # channel bit rate
    payload_bits: 8184  # E[P], payload per frame
time:
  step_s: 0.01  # tau: control and simulation step
  timeout_s: 60  # a run stops here
  sample_interval_s: 0.1  # between timeseries.csv rows
  uv_sample_interval_s: 0.1  # between uvs.csv rows
  max_wall_s: 0  # wall-clock budget of a run: it ends there (end_reason wall_budget) and then depends on the machine; 0 = none
sensor:
  enabled: true  # ray-cast obstacle sensing (worlds with obstacles only)
  pattern: sphere  # sphere: Fibonacci sphere; grid: azimuth x elevation
  horizontal_rays: 16  # grid: rays per elevation ring
  vertical_rays: 4  # grid: elevation rings; sphere: total rays = horizontal x vertical
  fov_horizontal_deg: 360  # grid: horizontal field of view
  fov_vertical_deg: 90  # grid: vertical field of view
  range_m: 0  # maximum range; 0 = D_c (vmcs.collision_range_m)
  rate_hz: 20  # scans per second per UV
  noise_std_m: 0  # Gaussian range noise (standard deviation)
  reference_rays: 64  # total hit weight of a surface filling the view (ray-count normalisation)
faults:
  uv_failure_rate_per_s: 0  # each working UV fails at this rate (exponential lifetimes); a failed UV stops for good
  failures_at_s: {}
  message_loss: 0  # probability that a message is lost on one link: a broadcast one neighbour misses, a command on one hop
  position_error_std_m: 0  # error of each UV's own position estimate per axis, drawn each step
stall:
  window_s: 5  # a UV with a goal that moved less than min_progress_m over this long is stalled (at least 10 steps)
  min_progress_m: 1  # net displacement over window_s below which a UV with a goal is stalled
vmcs:
  collision_range_m: 16.2  # D_c (eq. 3)
  collision_range_per_comm_range: 0  # > 0: D_c = this x network.range_m instead of collision_range_m
  obstacle_horizon_s: 0.3  # t_o: sensed obstacle points (not UVs) repel within D_o = min(max(r + t_o x V_max, obstacle_range_min_radii x r), D_c) (r: body radius) (eq. 3 with D_o); 0 = D_c, the paper's reading (beyond the paper)
  obstacle_range_min_radii: 4  # with obstacle_horizon_s > 0, D_o is at least this many body radii, whatever V_max: the push of a wall at the body must beat the home pull of eq. 6 (0 = no floor; beyond the paper)
  mission_range_m: 60.3  # D_m (eq. 5)
  gain_collision: 160  # G_c (eq. 2)
  gain_mission: 1.59  # G_m (eq. 2)
  gain_network: 10.4  # G_n (eq. 2)
  load_threshold_fraction: 0.925  # C_thresh / C_max (eq. 6)
  station_exponent_cap: 6.18  # cap of C_i - C_thresh inside exp() in eq. 6
  collision_min_distance_m: 0.001  # eq. 3 is evaluated at least at this distance (log diverges at 0)
  max_next_hops: 2  # |H| limit (Sec. IV-C)
  gateway_reconnect_probability: 0.05  # chance per loop to run Alg. 1 lines 5-8
  max_hop_count: 64  # cap of c (no route believed)
  strain_ratio: 0.804  # kappa in Alg. 1 line 4
  return_when_idle: true  # loaded UVs that know of no target head home
  full_ignores_targets: true  # a full UV is not attracted by targets
  mappings: []  # non-movement mappings besides move
  escape: none  # beyond the paper, methods to combine (none = the paper): commit (a stalled UV attends to its nearest target alone until it is empty or out of range); geodesic (eq. 5-6 along shortest paths through the map); yield (a stalled UV that hears a UV nearer to its nearest target leaves that target to it for one stall window)
  geodesic_cell_m: 0  # escape geodesic: cell edge of the shortest-path grid; 0 = geodesic_cell_radii x uvs.body_radius_m
  geodesic_refresh_s: 1  # escape geodesic with world.sensing_map: a UV remakes its grid and fields from its own sensed map at most this often, when the map has changed
  geodesic_cell_radii: 3  # escape geodesic with geodesic_cell_m 0: the cell edge in body radii
  tx_power:
    min_dbm: 0  # P_min at |A| = 0
    max_dbm: 20  # P_max at |A| >= saturation
    saturation: 20  # |A| giving max_dbm
routes:
  planner: RRTConnect  # scheme centralized-ompl: OMPL planner (vmcs plan --help lists them)
  time_budget_s: 0.2  # wall-clock cap on planning per route: a route it cuts short (routes_cut_by_clock) makes the run depend on the machine
  iteration_budget: 2000  # planner iterations per route, for solving and again for simplifying: ends planning by a count, so runs depend on their seed alone (0 = the clock alone, time_budget_s)
  simplify: true  # shortcut and smooth each path
  planning_time_as_delay: false  # planning time adds to the command delay (wall clock: not reproducible)
  params: {}
  map: truth  # plan in the true world, or in the station's sensed map (needs world.sensing_map: true)
  unknown: free  # map: sensed: cells no UV has reported count as
  map_update_interval_s: 1  # map: sensed: the station copies its sensed map for planning at most this often (0 = every step with new scans)
  separation: none  # none; hold: a UV holds for a step rather than come closer than 2 uvs.body_radius_m + separation_margin_m to another UV (Rule S; beyond the paper)
  separation_margin_m: 0.25  # separation hold: the gap kept between bodies
  separation_yield_s: 0.5  # separation hold: a UV held this long steps to its right of the nearest UV until it has moved the separation (a head-on pair passes)
