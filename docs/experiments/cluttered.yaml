# Beyond the paper: VMCS, the centralized scheme and its OMPL-planned variant in the
# shipped cluttered worlds (maps/*.bt), 30 seeds each, default mission otherwise.
name: cluttered
seed: 301
seeds: 30
base: ../scenarios/default.yaml
scenario:
  mission: {completion: targets_empty}
schemes: [vmcs, centralized, centralized-ompl]
parameters:
  world.map: [../../maps/forest.bt, ../../maps/urban.bt, ../../maps/boxes.bt]
