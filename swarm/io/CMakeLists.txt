vmcs_add_module(swarm_io
  SOURCES
    src/run_output.cpp
    src/map_info.cpp
    src/recording.cpp
  PUBLIC_DEPS vmcs::swarm_mission nlohmann_json::nlohmann_json)
