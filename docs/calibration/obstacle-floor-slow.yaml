# The floor of D_o (docs/model.md, "Obstacle horizon") at speeds far below the fit's: ../shared's
# real map and the corpus's pillar hall, apartment and corridor (fitted), flown at 0.5 and 1 m/s
# with the default floor of 4 body radii. 30 seeds per cell, disjoint from every reported
# experiment; vmcs and vmcs-geodesic-yield. Stated before the run: 0 UV-obstacle collisions.
name: calibration-obstacle-floor-slow
seed: 9307
seeds: 30
base: ../scenarios/default.yaml
schemes: [vmcs, vmcs-geodesic-yield]
parameters:
  world.map: [../../../shared/maps/ecmrv4_withfree.ot, ../../maps/corpus/pillars.bt, ../../maps/corpus/apartment.bt,
              ../../maps/corpus/corridor.bt]
  uvs.max_speed_mps: [0.5, 1]
