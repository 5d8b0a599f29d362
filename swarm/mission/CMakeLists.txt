vmcs_add_module(swarm_mission
  SOURCES
    src/schemes.cpp
    src/scenario_io.cpp
    src/mission.cpp
    src/fit.cpp
  PUBLIC_DEPS vmcs::swarm_core vmcs::swarm_engine
  # the scheme is private: what builds on a mission (io, service, apps) sees it only
  # through Controller, unless it links vmcs::swarm_scheme itself
  PRIVATE_DEPS vmcs::swarm_scheme yaml-cpp)
