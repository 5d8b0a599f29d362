vmcs_add_module(mapping
  SOURCES src/environment.cpp
  PUBLIC_DEPS Eigen3::Eigen)
