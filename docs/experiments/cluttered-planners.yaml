# The OMPL-planned scheme with several planners in the shipped worlds (30 seeds each).
# The optimizing planners return their best path within the route budget.
name: cluttered-planners
seed: 302
seeds: 30
base: ../scenarios/default.yaml
scenario:
  mission: {completion: targets_empty}
  routes: {time_budget_s: 0.02}
schemes: [centralized-ompl]
parameters:
  world.map: [../../maps/forest.bt, ../../maps/urban.bt, ../../maps/boxes.bt]
  routes.planner: [RRTstar, BITstar]
