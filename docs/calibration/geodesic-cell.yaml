# Calibration of vmcs.geodesic_cell_radii (the geodesic grid's cell edge in body radii, with
# vmcs.geodesic_cell_m 0), a parameter the paper does not have: chosen on the shipped cluttered
# worlds and the real map together, seeds disjoint from every reported experiment
# (docs/calibration.md, "Geodesic cell"; scripts/calibrate_beyond.py --study geodesic-cell).
name: calibration-geodesic-cell
seed: 9501
seeds: 20
base: ../scenarios/default.yaml
scenario:
  mission: {completion: targets_empty}
schemes: [vmcs-geodesic, vmcs-geodesic-yield]
parameters:
  world.map: [../../maps/forest.bt, ../../maps/urban.bt, ../../maps/boxes.bt]
  vmcs.geodesic_cell_radii: [1.5, 2, 3, 4]
