# swarm/ in five parts, each its own library with its own include root, so an include that
# runs the wrong way does not compile (CONTRIBUTING.md, "Layers"):
#   core     the vocabulary every part shares: the mission's description (Scenario and its
#            blocks, settings) and the contract between a scheme and the engine (Observation,
#            Controller, Operation, broadcasts, stall detection, run summaries)
#   scheme   the paper's scheme: potentials, Algorithm 1, the operation mappings, the VMCS
#            controller with its escape methods and geodesic attraction          (core)
#   engine   the simulation: the Simulator and its stages, sensors, radio links, metrics
#                                                                                (core)
#   mission  what assembles a run: the scheme registry, scenario files, the factories of a
#            mission's environment and sensor, the fit to a map         (core, scheme, engine)
#   io       what a run writes: run folders, recordings, map info              (mission)
# vmcs::swarm is all five.
add_subdirectory(core)
add_subdirectory(scheme)
add_subdirectory(engine)
add_subdirectory(mission)
add_subdirectory(io)

add_library(vmcs_swarm INTERFACE)
add_library(vmcs::swarm ALIAS vmcs_swarm)
set_target_properties(vmcs_swarm PROPERTIES EXPORT_NAME swarm)
target_link_libraries(vmcs_swarm INTERFACE vmcs::swarm_core vmcs::swarm_scheme vmcs::swarm_engine vmcs::swarm_mission
  vmcs::swarm_io)
install(TARGETS vmcs_swarm EXPORT vmcsTargets)
