# Golden case: a continuous schedule whose active targets pass the spatial index's threshold
# (64: fewer are scanned, more are searched in the k-d tree).
uvs: {count: 10}
mission: {schedule: continuous, interval_s: 0.05, load_min: 2000, load_max: 4000, spawn_time_s: 1}
time: {timeout_s: 12}
seed: 4
