# Beyond the paper (issue 13): VMCS with an escape method (vmcs.escape) in the shipped cluttered
# worlds, 30 seeds each; docs/results.md compares them with vmcs and centralized-ompl of
# cluttered.yaml (unpaired: a run's seed comes from its experiment and run number).
name: cluttered-escape
seed: 305
seeds: 30
base: ../scenarios/default.yaml
scenario:
  mission: {completion: targets_empty}
schemes: [vmcs-commit, vmcs-yield, vmcs-geodesic, vmcs-geodesic-yield]
parameters:
  world.map: [../../maps/forest.bt, ../../maps/urban.bt, ../../maps/boxes.bt]
