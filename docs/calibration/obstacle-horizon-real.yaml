# The same calibration on the real indoor map (its scaled-down mission, maps/real-indoor.yaml).
name: calibration-obstacle-horizon-real
seed: 9303
seeds: 20
base: ../../maps/real-indoor.yaml
scenario:
  mission: {completion: targets_empty}
  # The study set t_o before D_o had its floor of 4 body radii (docs/model.md, "Obstacle
  # horizon"): the floor off, the study runs as it ran.
  vmcs: {obstacle_range_min_radii: 0}
schemes: [vmcs]
parameters:
  vmcs.obstacle_horizon_s: [0, 0.05, 0.1, 0.15, 0.2, 0.3]
