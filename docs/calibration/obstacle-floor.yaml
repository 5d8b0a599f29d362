# The floor of D_o (vmcs.obstacle_range_min_radii, docs/model.md "Obstacle horizon"): UVs flown
# slower than the fit chooses on ../shared's real map (fitted: r = 0.34 m, 4 m/s) and the corpus's
# pillar hall (r = 0.28 m, 5 m/s), with the floor off (0: D_o = r + t_o V_max) and at 4 body
# radii. 30 seeds per cell, seeds disjoint from every reported experiment; plain vmcs. Stated
# before the run: with the floor, 0 UV-obstacle collisions in every cell. Runs are unpaired
# (docs/sweeps.md): the floor's cells fly other missions than the floor-off cells.
name: calibration-obstacle-floor
seed: 9305
seeds: 30
base: ../scenarios/default.yaml
schemes: [vmcs]
parameters:
  world.map: [../../../shared/maps/ecmrv4_withfree.ot, ../../maps/corpus/pillars.bt]
  uvs.max_speed_mps: [1.5, 2.5]
  vmcs.obstacle_range_min_radii: [0, 4]
