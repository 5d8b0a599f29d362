find_package(octomap REQUIRED)
add_executable(test_baselines test_registry.cpp test_centralized.cpp test_path_planner.cpp test_planner_benchmark.cpp test_separation.cpp)
find_package(SQLite3 REQUIRED)
target_link_libraries(test_baselines PRIVATE vmcs::baselines octomap SQLite::SQLite3 GTest::gtest_main)
target_compile_definitions(test_baselines PRIVATE VMCS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vmcs_set_warnings(test_baselines)
vmcs_discover_tests(test_baselines "baselines." unit
                    SLOW Registry.PlannedSchemeOnTheSensedMapHasNoObstacleCollisionsInTheShippedWorlds)
