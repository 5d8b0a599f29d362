# The same calibration on the real indoor map (its scaled-down mission, maps/real-indoor.yaml).
name: calibration-geodesic-cell-real
seed: 9503
seeds: 20
base: ../../maps/real-indoor.yaml
scenario:
  mission: {completion: targets_empty}
schemes: [vmcs-geodesic, vmcs-geodesic-yield]
parameters:
  vmcs.geodesic_cell_radii: [1.5, 2, 3, 4]
