# Golden case (issue 33's guard): every fault at once in open space.
uvs: {count: 20}
mission: {targets: 8}
time: {timeout_s: 40}
faults: {uv_failure_rate_per_s: 0.01, failures_at_s: {3: 5.5}, message_loss: 0.2, position_error_std_m: 0.3}
seed: 11
