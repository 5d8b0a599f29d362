# The geodesic escape on sensed maps on the real indoor map (maps/real-indoor.yaml), 30 seeds.
name: cluttered-escape-sensed-real
seed: 321
seeds: 30
base: ../../maps/real-indoor.yaml
scenario:
  mission: {completion: targets_empty}
  world: {sensing_map: true}
schemes: [vmcs, vmcs-geodesic, vmcs-geodesic-yield]
