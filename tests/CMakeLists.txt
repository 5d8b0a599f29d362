find_package(GTest REQUIRED)
include(GoogleTest)
add_subdirectory(mapping)
add_subdirectory(swarm)
add_subdirectory(baselines)
add_subdirectory(apps)
add_subdirectory(consumer)
add_subdirectory(scripts)
add_subdirectory(headers)

# The reproduction pipeline end to end, reduced (2 seeds, a 30 s robustness run), so it
# cannot rot. The full run is scripts/reproduce.sh (docs/results.md).
if(VMCS_BUILD_APPS)
  add_test(NAME experiments.reduced_pipeline
    COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/reproduce.sh --seeds 2 --hour-s 30
            --out ${CMAKE_CURRENT_BINARY_DIR}/reproduce)
  set_tests_properties(experiments.reduced_pipeline PROPERTIES TIMEOUT 600)
endif()
