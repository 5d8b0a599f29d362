# The real indoor map of ../shared/maps (scaled-down mission of maps/real-indoor.yaml), 30 seeds.
name: cluttered-real
seed: 303
seeds: 30
base: ../../maps/real-indoor.yaml
scenario:
  mission: {completion: targets_empty}
schemes: [vmcs, centralized, centralized-ompl]
