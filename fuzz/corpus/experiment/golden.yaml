# Golden-output sweep (tests/golden): two schemes, two swarm sizes, two seeds each.
name: golden
seed: 77
seeds: 2
base: ../../docs/scenarios/default.yaml
scenario:
  mission: {targets: 6, completion: targets_empty}
schemes: [vmcs, centralized]
parameters:
  uvs.count: [10, 20]
