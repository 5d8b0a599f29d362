# The escape methods on the real indoor map of ../shared/maps (maps/real-indoor.yaml), 30 seeds.
name: cluttered-escape-real
seed: 307
seeds: 30
base: ../../maps/real-indoor.yaml
scenario:
  mission: {completion: targets_empty}
schemes: [vmcs-commit, vmcs-yield, vmcs-geodesic, vmcs-geodesic-yield]
