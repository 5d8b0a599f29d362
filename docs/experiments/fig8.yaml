# Fig. 8: the minimum distance between UVs, over many seeds (the paper shows one run):
# the default mission (10 UVs, |M| = 5), VMCS; each run's min_uv_distance_after_spawn_m.
name: fig8
seed: 8
seeds: 30
base: ../scenarios/default.yaml
scenario:
  mission: {completion: targets_empty}
schemes: [vmcs]
