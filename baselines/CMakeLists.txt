vmcs_add_module(baselines
  SOURCES src/registry.cpp src/centralized.cpp
  PUBLIC_DEPS vmcs::swarm)
