vmcs_add_module(swarm_scheme
  SOURCES
    src/potentials.cpp
    src/topology.cpp
    src/operation_mapping.cpp
    src/geodesic.cpp
    src/vmcs_controller.cpp
  PUBLIC_DEPS vmcs::swarm_core)
