# Golden case: the station plans OMPL routes in the map its UVs sensed.
world: {map: ../../../maps/forest.bt, sensing_map: true}
scheme: centralized-ompl
routes: {map: sensed, unknown: free, map_update_interval_s: 1, time_budget_s: 60}  # the iteration budget decides, never the clock (ASan runs it too)
uvs: {count: 4}
mission: {targets: 2}
time: {timeout_s: 6}
seed: 3
