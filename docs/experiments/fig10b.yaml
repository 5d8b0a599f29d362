# Fig. 10b: mission size |M| in {10, 20, 40}, W_max = 30 m, |N| = 10.
name: fig10b
seed: 102
seeds: 30
base: ../scenarios/default.yaml
scenario:
  mission: {completion: targets_empty}
schemes: [vmcs]
parameters:
  mission.targets: [10, 20, 40]
