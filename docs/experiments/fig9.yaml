# Fig. 9: VMCS vs the centralized scheme, 10 to 50 UVs (|M| = 10: the paper does not say).
name: fig9
seed: 9
seeds: 30
base: ../scenarios/default.yaml
scenario:
  mission: {targets: 10, completion: targets_empty}
schemes: [vmcs, centralized]
parameters:
  uvs.count: [10, 20, 30, 40, 50]
