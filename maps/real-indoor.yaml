# The real indoor OctoMap of ../shared/maps (17 x 18 x 2 m, 0.125 m): a small, low
# world, so the swarm is scaled down: 4 UVs, 2 targets, short ranges, slow flight.
world:
  map: ../../shared/maps/ecmrv4_withfree.ot   # relative to this file
  unknown: occupied
  placement_clearance_m: 0.3
uvs:
  count: 4
  max_speed_mps: 2
  start_radius_m: 2
  start_spacing_m: 0.6
  body_radius_m: 0.2
mission:
  targets: 2
  pickup_distance_m: 0.5
  station_distance_m: 0.5
  target_margin_m: 0.3
  gateway_m: [8.5, 9, 1]
network:
  range_m: 8
vmcs:
  collision_range_m: 2
  mission_range_m: 25
  gain_network: 25
