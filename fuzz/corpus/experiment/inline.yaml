name: inline
seeds: 3
schemes: [vmcs, centralized]
scenario:
  uvs: {count: 4}
  time: {timeout_s: 5}
parameters:
  network.range_m: [20, 30]
  world.map: ["~", forest.bt]
