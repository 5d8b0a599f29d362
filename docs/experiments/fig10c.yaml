# Fig. 10c: swarm size |N| in {5, 10, 20, 40} (our choice: the paper gives none), W_max = 30 m, |M| = 20.
name: fig10c
seed: 103
seeds: 30
base: ../scenarios/default.yaml
scenario:
  mission: {targets: 20, completion: targets_empty}
schemes: [vmcs]
parameters:
  uvs.count: [5, 10, 20, 40]
