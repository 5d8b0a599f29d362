add_executable(test_mapping test_environment.cpp)
target_link_libraries(test_mapping PRIVATE vmcs::mapping GTest::gtest_main)
vmcs_set_warnings(test_mapping)
gtest_discover_tests(test_mapping TEST_PREFIX "mapping.")
