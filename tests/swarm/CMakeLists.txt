add_executable(test_swarm
  test_potentials.cpp
  test_operation.cpp
  test_topology.cpp
  test_spatial_index.cpp
  test_network.cpp
  test_scenario_io.cpp
  test_simulator.cpp
  test_run_output.cpp
  test_cluttered.cpp
  test_recording.cpp
  test_throughput.cpp
  test_vmcs_agent.cpp
  test_faults.cpp
  test_fit.cpp
  test_links.cpp
  test_sensing_map.cpp
  test_stall.cpp
  test_escape.cpp
  test_stages.cpp)
find_package(octomap REQUIRED)
target_link_libraries(test_swarm PRIVATE vmcs::swarm octomap GTest::gtest_main)
target_compile_definitions(test_swarm PRIVATE VMCS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vmcs_set_warnings(test_swarm)
vmcs_discover_tests(test_swarm "swarm." unit SLOW ClutteredMission.ShippedWorldsNoObstacleCollisionsOver20Seeds)
