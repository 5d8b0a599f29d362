# The Slurm test's sweep (tests/slurm/slurm_sweep.sh): 16 runs of about a second each, so a
# shard can be killed mid-run. @ROOT@ is replaced by the source tree.
name: slurm
seed: 11
seeds: 8
base: @ROOT@/docs/scenarios/default.yaml
scenario:
  mission: {schedule: continuous, interval_s: 2}
  time: {timeout_s: 3600}
schemes: [vmcs, centralized]
