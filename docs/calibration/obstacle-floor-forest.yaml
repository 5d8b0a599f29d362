# Where 4 body radii are not enough (docs/model.md, "Obstacle horizon"): the shipped forest flown
# at 5 m/s (D_o = r + t_o V_max = 2 m = 4 r, so the default floor does not bind) and at floors of
# 7 and 13 radii (13: the D_o of the default 20 m/s). 30 seeds per cell, disjoint from every
# reported experiment; vmcs and vmcs-geodesic-yield; runs unpaired (docs/sweeps.md).
name: calibration-obstacle-floor-forest
seed: 9306
seeds: 30
base: ../../maps/forest.yaml
schemes: [vmcs, vmcs-geodesic-yield]
parameters:
  uvs.max_speed_mps: [5]
  vmcs.obstacle_range_min_radii: [4, 7, 13]
