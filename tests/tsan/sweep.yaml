# ThreadSanitizer's parallel sweep (scripts/ci-sanitizers.sh runs it as the test Sweep.EverySchemeIn
# OpenSpaceAndInAMapDoesNotDependOnThreads): every scheme, open space and a
# cluttered map, small enough for an instrumented build (TSan runs 5-15x slower). Routes end
# by their iteration budget; the wall-clock cap is set out of reach, so the 1- and 2-thread
# sweeps agree however slow the instrumented build runs.
name: tsan
seed: 5
seeds: 2
base: ../../docs/scenarios/default.yaml
scenario:
  uvs: {count: 6}
  mission: {targets: 3}
  time: {timeout_s: 8}
  routes: {time_budget_s: 60}
schemes: [vmcs, centralized, centralized-ompl]
parameters:
  world.map: [~, ../../maps/forest.bt]
