find_package(octomap REQUIRED)
find_package(fcl REQUIRED)
vmcs_add_module(mapping
  SOURCES src/environment.cpp src/body_check.cpp src/input_file.cpp src/file_lock.cpp src/output_file.cpp src/occupancy_world.cpp src/distance_transform.cpp src/generators.cpp
    src/collision_checker.cpp
    src/point_cloud.cpp src/scan_set.cpp src/sensed_map.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS octomap fcl yaml-cpp)
