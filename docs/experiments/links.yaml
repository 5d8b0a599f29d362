# Beyond the paper: radio links that the map obstructs (network.link_model). VMCS and the
# OMPL-planned centralized scheme in the shipped worlds, under the paper's unit disk and under
# line of sight (a link also needs a wall-free line), 30 seeds each, default mission otherwise.
name: links
seed: 311
seeds: 30
base: ../scenarios/default.yaml
scenario:
  mission: {completion: targets_empty}
schemes: [vmcs, centralized-ompl]
parameters:
  world.map: [../../maps/forest.bt, ../../maps/urban.bt, ../../maps/boxes.bt]
  network.link_model: [disk, line_of_sight]
