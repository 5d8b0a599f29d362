# Issue 34: maps as users bring them, each run from the map alone. The corpus maps that run
# (vmcs.corpus; `scripts/make_corpus.py maps/corpus` makes them, docs/worlds.md "The map
# corpus"), the shipped maps and ../shared's real map, with the default scenario fitted to each
# map and nothing else set. 30 seeds per map and scheme: plain VMCS, the escape variant that did
# best on the real map (vmcs-geodesic-yield, docs/results.md "escape from stalls"), and the
# planner baseline. Stated before the run: every VMCS scheme has 0 UV-obstacle collisions on
# every map (issue 34's criterion); completions, RMST and UV-UV contacts are reported per map and
# scheme without a verdict between schemes (runs are unpaired: docs/sweeps.md). The first run
# (seed 341) found 13 UV-obstacle collisions, all in the first 0.05 s: UVs moving blind before
# their first scan; the fit's V_max rule for it (docs/worlds.md) was made from that run, so the
# reported run uses seeds not used then. The campus-size map came later, as the last map of the
# list: runs are numbered parameters first, so the other maps' runs keep their numbers and seeds.
name: corpus
seed: 342
seeds: 30
base: ../scenarios/default.yaml
schemes: [vmcs, vmcs-geodesic-yield, centralized-ompl]
parameters:
  world.map: [../../maps/corpus/corridor.bt, ../../maps/corpus/pillars.bt, ../../maps/corpus/apartment.bt,
              ../../maps/forest.bt, ../../maps/urban.bt, ../../maps/boxes.bt,
              ../../maps/../../shared/maps/ecmrv4_withfree.ot, ../../maps/corpus/campus.bt]
