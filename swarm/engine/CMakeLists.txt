vmcs_add_module(swarm_engine
  SOURCES
    src/spatial_index.cpp
    src/network.cpp
    src/links.cpp
    src/ray_sensor.cpp
    src/sensing_map.cpp
    src/fault_injector.cpp
    src/target_field.cpp
    src/reachable_space.cpp
    src/start_room.cpp
    src/radio_graph.cpp
    src/throughput.cpp
    src/metrics.cpp
    src/simulator.cpp
  PUBLIC_DEPS vmcs::swarm_core
  PRIVATE_DEPS nanoflann::nanoflann)
