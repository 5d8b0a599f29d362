find_package(ompl REQUIRED)
find_package(Threads REQUIRED)
vmcs_add_module(baselines
  SOURCES src/registry.cpp src/centralized.cpp src/delay.cpp src/path_planner.cpp src/plan_request.cpp
          src/planner_benchmark.cpp src/separation.cpp
  PUBLIC_DEPS vmcs::swarm
  PRIVATE_DEPS ${OMPL_LIBRARIES} Threads::Threads)
target_include_directories(vmcs_baselines SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
