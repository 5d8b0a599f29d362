# Issue 35, item 2: the comms-free oracle. centralized-ompl in the shipped cluttered worlds with
# the radio of the cluttered experiments (network.range_m 30 m, the paper's disk) and with an
# unlimited one (1e6 m, beyond any box: every UV always has a one-hop route to the gateway, so the
# relay rule never holds or moves a UV), each without and with the separation rule (routes.
# separation: hold, Rule S). The share of the planner's failures that the oracle removes is the
# share due to the radio. 30 seeds per cell. Stated before the run: counts per cell (completed,
# safe completions, collisions, UV-UV contacts) without a verdict between cells: runs are unpaired
# until paired seeds land (issue 35, item 4; docs/sweeps.md), so this measures, it does not test.
# Reported in the issue 35 note of 2026-12-24 (`python3 -m vmcs.results FILE --by world.map
# network.range_m routes.separation`); docs/results.md gets it with the regeneration of item 6.
name: planner-radio
seed: 350
seeds: 30
base: ../scenarios/default.yaml
scenario:
  mission: {completion: targets_empty}
schemes: [centralized-ompl]
parameters:
  world.map: [../../maps/forest.bt, ../../maps/urban.bt, ../../maps/boxes.bt]
  network.range_m: [30, 1000000]
  routes.separation: [none, hold]
