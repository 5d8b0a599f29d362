# the corridor with the values proto/survey.py fits (design.md 4.3), set by hand
world: {map: ../maps/corridor.bt, placement_clearance_m: 0.15}
uvs: {body_radius_m: 0.13, start_spacing_m: 0.32, max_speed_mps: 3.5, start_radius_m: 2.55}
mission: {pickup_distance_m: 2.25, station_distance_m: 1.3}
network: {range_m: 6.3}
vmcs: {collision_range_m: 3.15, mission_range_m: 19.5}
