add_executable(test_baselines test_registry.cpp test_centralized.cpp)
target_link_libraries(test_baselines PRIVATE vmcs::baselines GTest::gtest_main)
vmcs_set_warnings(test_baselines)
gtest_discover_tests(test_baselines TEST_PREFIX "baselines.")
