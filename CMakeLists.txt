cmake_minimum_required(VERSION 3.22)
project(vmcs VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "APF-based decentralized swarm control of unmanned vehicles in 3D occupancy maps")

option(VMCS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(VMCS_BUILD_APPS "Build the vmcs command-line tool" ON)
option(VMCS_WARNINGS_AS_ERRORS "Treat compiler warnings on vmcs targets as errors" OFF)
option(VMCS_ENABLE_LTO "Link-time optimisation in optimised builds (inlines the potentials into the agent loop)" ON)
option(VMCS_BUILD_PYTHON "Build the Python package (pybind11; off in sanitizer and fuzz builds)" ON)
find_program(VMCS_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)  # Debian's: numpy, pytest (deps-debian.txt)
if(NOT VMCS_PYTHON)
  find_program(VMCS_PYTHON python3 REQUIRED)
endif()
option(BUILD_SHARED_LIBS "Build the vmcs libraries as shared libraries (default: static)" OFF)
set(VMCS_SANITIZE "" CACHE STRING
    "Build everything with these sanitizers: address,undefined or thread (empty: none)")
option(VMCS_FUZZ "Build the libFuzzer harnesses in fuzz/ (clang only; implies VMCS_SANITIZE=address,undefined if unset)" OFF)

if(VMCS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "VMCS_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  if(NOT VMCS_SANITIZE)
    set(VMCS_SANITIZE "address,undefined" CACHE STRING "" FORCE)
  endif()
  # Coverage feedback in every library the harnesses reach.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

if(VMCS_SANITIZE)
  # Whole program, tests included, so the runtime sees every allocation; LTO off (it hides frames).
  add_compile_options(-fsanitize=${VMCS_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${VMCS_SANITIZE})
  set(VMCS_ENABLE_LTO OFF CACHE BOOL "" FORCE)
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
if(VMCS_ENABLE_LTO)
  include(CheckIPOSupported)
  check_ipo_supported(RESULT vmcs_ipo_ok OUTPUT vmcs_ipo_msg LANGUAGES CXX)
  if(vmcs_ipo_ok)
    # On the libraries and what ships (the vmcs program, the Python module), not on the test
    # programs: they link the libraries' machine code (fat LTO objects) and skip a whole-program
    # optimisation per test binary (about 80 s of a 2-core build). vmcs_enable_lto(target).
    set(VMCS_LTO_ACTIVE ON)
  else()
    message(STATUS "vmcs: LTO not supported here: ${vmcs_ipo_msg}")
  endif()
endif()
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
include(VmcsWarnings)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nanoflann REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)  # for clang-tidy (scripts/lint.sh)

add_subdirectory(mapping)
add_subdirectory(swarm)
add_subdirectory(baselines)
add_subdirectory(experiments)
if(VMCS_BUILD_APPS)
  add_subdirectory(service)
  add_subdirectory(apps)
endif()
# The Python package needs the libraries only (not the service nor the apps).
# An instrumented module loads only into an interpreter run with the sanitizer's runtime
# preloaded: the sanitizer job opts in (its Python tests preload it, tests/python).
option(VMCS_PYTHON_UNDER_SANITIZERS "With VMCS_SANITIZE: build the Python package too (its tests preload the runtime)" OFF)
if(VMCS_BUILD_PYTHON AND (NOT VMCS_SANITIZE OR VMCS_PYTHON_UNDER_SANITIZERS))
  add_subdirectory(python)
endif()

if(VMCS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VMCS_FUZZ)
  add_subdirectory(fuzz)
endif()

# ---- install / export: find_package(vmcs) gives vmcs::mapping, vmcs::swarm, vmcs::baselines, vmcs::experiments
install(EXPORT vmcsTargets NAMESPACE vmcs:: FILE vmcsTargets.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vmcs)
configure_package_config_file(cmake/vmcsConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/vmcsConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vmcs)
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/vmcsConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/vmcsConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/vmcsConfigVersion.cmake"
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vmcs)
