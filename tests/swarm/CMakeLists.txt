add_executable(test_swarm
  test_potentials.cpp
  test_operation.cpp
  test_topology.cpp
  test_spatial_index.cpp
  test_network.cpp
  test_scenario_io.cpp
  test_simulator.cpp
  test_run_output.cpp)
target_link_libraries(test_swarm PRIVATE vmcs::swarm GTest::gtest_main)
vmcs_set_warnings(test_swarm)
gtest_discover_tests(test_swarm TEST_PREFIX "swarm." DISCOVERY_TIMEOUT 30)
