# Issue 34: maps as users bring them, each run from the map alone. The corpus maps that run
# (vmcs.corpus; `scripts/make_corpus.py maps/corpus` makes them, docs/worlds.md "The map
# corpus"), the shipped maps and ../shared's real map, with the default scenario fitted to each
# map and nothing else set. 30 seeds per map and scheme: plain VMCS, the escape variant that did
# best on the real map (vmcs-geodesic-yield, docs/results.md "escape from stalls"), and the
# planner baseline. Stated before the run: every VMCS scheme has 0 UV-obstacle collisions on
# every map (issue 34's criterion); completions, RMST and UV-UV contacts are reported per map and
# scheme without a verdict between schemes (runs are unpaired: docs/sweeps.md).
name: corpus
seed: 341
seeds: 30
base: ../scenarios/default.yaml
schemes: [vmcs, vmcs-geodesic-yield, centralized-ompl]
parameters:
  world.map: [../../maps/corpus/corridor.bt, ../../maps/corpus/pillars.bt, ../../maps/corpus/apartment.bt,
              ../../maps/forest.bt, ../../maps/urban.bt, ../../maps/boxes.bt,
              ../../../shared/maps/ecmrv4_withfree.ot]
