scheme: centralized-ompl
world:
  map: forest.bt
uvs: {count: 3}
routes:
  planner: PRM
  params: {max_nearest_neighbors: 8}
