# Calibration of vmcs.obstacle_horizon_s (t_o: sensed obstacles repel within D_o = min(r + t_o V_max, D_c) (r: body radius)),
# a parameter the paper does not have (its only obstacles are UVs), so its figures do not
# constrain it: chosen on the shipped cluttered worlds, seeds disjoint from every reported
# experiment (docs/calibration/notes.md, "Obstacle horizon"; scripts/calibrate_beyond.py).
name: calibration-obstacle-horizon
seed: 9301
seeds: 20
base: ../scenarios/default.yaml
scenario:
  mission: {completion: targets_empty}
  # The study set t_o before D_o had its floor of 4 body radii (docs/model.md, "Obstacle
  # horizon"): the floor off, the study runs as it ran.
  vmcs: {obstacle_range_min_radii: 0}
schemes: [vmcs]
parameters:
  world.map: [../../maps/forest.bt, ../../maps/urban.bt, ../../maps/boxes.bt]
  vmcs.obstacle_horizon_s: [0, 0.05, 0.1, 0.15, 0.2, 0.3]
