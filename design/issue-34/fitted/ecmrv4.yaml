# ecmrv4 with the values proto/survey.py fits (design.md 4.3), set by hand
world: {map: /work/shared/maps/ecmrv4_withfree.ot, placement_clearance_m: 0.25}
uvs: {body_radius_m: 0.27, start_spacing_m: 0.67, max_speed_mps: 7, start_radius_m: 4.05}
mission: {pickup_distance_m: 1.9, station_distance_m: 1.1}
network: {range_m: 5.3}
vmcs: {collision_range_m: 2.65, mission_range_m: 16.5}
