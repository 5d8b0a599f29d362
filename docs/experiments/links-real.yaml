# Radio links in the real indoor map of ../shared/maps (the scaled-down mission of
# maps/real-indoor.yaml): unit disk vs line of sight through its walls, 30 seeds.
name: links-real
seed: 313
seeds: 30
base: ../../maps/real-indoor.yaml
scenario:
  mission: {completion: targets_empty}
schemes: [vmcs, centralized-ompl]
parameters:
  network.link_model: [disk, line_of_sight]
