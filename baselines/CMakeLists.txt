find_package(ompl REQUIRED)
find_package(Threads REQUIRED)
find_package(SQLite3 REQUIRED)
vmcs_add_module(baselines
  SOURCES src/registry.cpp src/centralized.cpp src/path_planner.cpp src/sweep.cpp src/results_db.cpp
  PUBLIC_DEPS vmcs::swarm
  PRIVATE_DEPS ${OMPL_LIBRARIES} yaml-cpp Threads::Threads SQLite::SQLite3)
target_include_directories(vmcs_baselines SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
