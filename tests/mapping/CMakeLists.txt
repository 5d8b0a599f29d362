find_package(octomap REQUIRED)
find_package(fcl REQUIRED)
add_executable(test_mapping test_environment.cpp test_input_file.cpp test_occupancy_world.cpp test_generators.cpp test_collision.cpp
  test_point_cloud.cpp test_scan_set.cpp test_body_check.cpp test_output_file.cpp)
target_link_libraries(test_mapping PRIVATE vmcs::mapping octomap fcl GTest::gtest_main)
target_compile_definitions(test_mapping PRIVATE VMCS_SHARED_MAPS="${PROJECT_SOURCE_DIR}/../shared/maps")
vmcs_set_warnings(test_mapping)
vmcs_discover_tests(test_mapping "mapping." unit)
