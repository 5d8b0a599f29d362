# Issue 34: every registered VMCS scheme on the corpus, not only the two of corpus.yaml. The same
# maps, each with the default scenario fitted to it and nothing else set, for the three escape
# variants corpus.yaml leaves out (vmcs-commit, vmcs-yield, vmcs-geodesic), 30 seeds per map and
# scheme, seeds disjoint from corpus.yaml's. A file of its own so that corpus.yaml's runs keep their
# numbers and seeds. Stated before the run: 0 UV-obstacle collisions for every scheme on every map
# (issue 34's criterion); completions are counted, not compared (runs unpaired: docs/sweeps.md).
# Reported in the issue 34 note of 2026-12-24 (`python3 -m vmcs.results FILE --by world.map scheme`).
name: corpus-variants
seed: 793
seeds: 30
base: ../scenarios/default.yaml
schemes: [vmcs-commit, vmcs-yield, vmcs-geodesic]
parameters:
  world.map: [../../maps/corpus/corridor.bt, ../../maps/corpus/pillars.bt, ../../maps/corpus/apartment.bt,
              ../../maps/forest.bt, ../../maps/urban.bt, ../../maps/boxes.bt,
              ../../maps/../../shared/maps/ecmrv4_withfree.ot, ../../maps/corpus/campus.bt]
