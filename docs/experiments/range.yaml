# Example sweep (Fig. 10a-like): communication range 20/30/40 m, VMCS and the
# centralized scheme, 30 seeds each. vmcs sweep docs/experiments/range.yaml -o range.jsonl
name: range
seed: 1
seeds: 30
base: ../scenarios/default.yaml
scenario:
  mission:
    targets: 10
    completion: targets_empty
schemes: [vmcs, centralized]
parameters:
  network.range_m: [20, 30, 40]
