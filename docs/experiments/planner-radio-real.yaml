# The comms-free oracle of planner-radio.yaml on the real indoor map (maps/real-indoor.yaml: its
# radio range is 8 m), 30 seeds per cell; the same statement before the run.
name: planner-radio-real
seed: 351
seeds: 30
base: ../../maps/real-indoor.yaml
scenario:
  mission: {completion: targets_empty}
schemes: [centralized-ompl]
parameters:
  network.range_m: [8, 1000000]
  routes.separation: [none, hold]
