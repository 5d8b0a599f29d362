vmcs_add_module(swarm
  SOURCES
    src/types.cpp
    src/potentials.cpp
    src/operation.cpp
    src/topology.cpp
    src/vmcs_controller.cpp
    src/spatial_index.cpp
    src/network.cpp
    src/scenario.cpp src/fit.cpp src/links.cpp src/sensing_map.cpp
    src/scenario_io.cpp
    src/faults.cpp src/fault_injector.cpp src/target_field.cpp src/radio_graph.cpp
    src/simulator.cpp src/stall.cpp src/geodesic.cpp
    src/run_output.cpp src/map_info.cpp
    src/recording.cpp
    src/ray_sensor.cpp
    src/throughput.cpp
    src/settings.cpp
    src/scheme_options.cpp
    src/schemes.cpp
    src/mission.cpp
    src/metrics.cpp
  PUBLIC_DEPS vmcs::mapping nlohmann_json::nlohmann_json
  PRIVATE_DEPS nanoflann::nanoflann yaml-cpp)
