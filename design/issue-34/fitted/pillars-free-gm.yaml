# the pillar field, unknown = free, with the values proto/survey.py fits (design.md 4.3), set by hand
world: {map: ../maps/pillars.bt, unknown: free, placement_clearance_m: 0.25}
uvs: {body_radius_m: 0.22, start_spacing_m: 0.55, max_speed_mps: 5.5, start_radius_m: 2.55}
mission: {pickup_distance_m: 2.3, station_distance_m: 1.3}
network: {range_m: 6.4}
vmcs: {gain_mission: 7.95, collision_range_m: 3.2, mission_range_m: 19.8}
