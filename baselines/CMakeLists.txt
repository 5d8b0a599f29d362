vmcs_add_module(baselines
  SOURCES src/registry.cpp
  PUBLIC_DEPS vmcs::swarm)
