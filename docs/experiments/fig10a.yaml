# Fig. 10a: communication range W_max in {20, 30, 40} m, |M| = 10, |N| = 10.
name: fig10a
seed: 101
seeds: 30
base: ../scenarios/default.yaml
scenario:
  mission: {targets: 10, completion: targets_empty}
schemes: [vmcs]
parameters:
  network.range_m: [20, 30, 40]
