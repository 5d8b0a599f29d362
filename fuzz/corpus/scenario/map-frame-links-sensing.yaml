world:
  bounds_m: [[-30, -30, -10], [30, 30, 10]]
  sensing_map: true
  sensing_prior: ~
  sensing_resolution_m: 0.5
  sensing_rate_hz: 2
network:
  range_m: 30
  link_model: multi_wall
  unknown_blocks_radio: true
  wall_loss_db: 3.4
  link_update_interval_s: 0.2
mission:
  gateway_m: [-2, 3, 1]
