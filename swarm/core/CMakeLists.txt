vmcs_add_module(swarm_core
  SOURCES
    src/types.cpp
    src/settings.cpp
    src/scenario.cpp
    src/faults.cpp
    src/ray_sensor_options.cpp
    src/scheme_options.cpp
    src/stall.cpp
  PUBLIC_DEPS vmcs::mapping nlohmann_json::nlohmann_json
  PRIVATE_DEPS yaml-cpp)
