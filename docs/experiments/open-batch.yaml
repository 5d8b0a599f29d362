# Beyond the paper (issue 13): the open-space trap of many targets. The default mission (10
# UVs, open space) with |M| = 20 and 40 targets at once, until every target is empty; plain VMCS
# parks between targets that pull from different sides (docs/model.md, "Escape from stalls").
# vmcs-geodesic is plain vmcs in open space (every goal in view) and is left out.
name: open-batch
seed: 317
seeds: 30
base: ../scenarios/default.yaml
scenario:
  mission: {completion: targets_empty}
schemes: [vmcs, vmcs-commit, vmcs-yield, centralized]
parameters:
  mission.targets: [20, 40]
