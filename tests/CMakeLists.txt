find_package(GTest REQUIRED)
include(GoogleTest)
# Label `pipeline`: end-to-end runs of scripts over the CLI (the reduced reproduction, the
# calibration study, the replay page in a browser), minutes long. The main build runs them;
# the sanitizer job (scripts/ci-sanitizers.sh) leaves them out with `-LE pipeline`: the C++
# they reach (sweeps, renders, replay pages) is what the CLI and render tests run there too,
# and under ASan they would take a large share of the CI budget.
# Under VMCS_SANITIZE the tests that reach OMPL run with its known leaks suppressed
# (tests/lsan.supp): gtest_discover_tests(... ${VMCS_SANITIZER_TEST_PROPERTIES}).
set(VMCS_SANITIZER_TEST_PROPERTIES)
if(VMCS_SANITIZE)
  set(VMCS_SANITIZER_TEST_PROPERTIES PROPERTIES ENVIRONMENT
      "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp;UBSAN_OPTIONS=print_stacktrace=1")
endif()
add_subdirectory(mapping)
add_subdirectory(swarm)
add_subdirectory(baselines)
add_subdirectory(experiments)
add_subdirectory(apps)
if(TARGET vmcs_service)
  add_subdirectory(service)
endif()
add_subdirectory(consumer)
if(TARGET vmcs_python_core AND TARGET vmcs)  # the tests compare with the CLI
  add_subdirectory(python)
endif()
add_subdirectory(scripts)
add_subdirectory(headers)

# The reproduction pipeline end to end, reduced (2 seeds, a 30 s robustness run), so it
# cannot rot. The full run is scripts/reproduce.sh (docs/results.md).
if(VMCS_BUILD_APPS)
  add_test(NAME experiments.reduced_pipeline
    COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/reproduce.sh --seeds 2 --hour-s 30
            --out ${CMAKE_CURRENT_BINARY_DIR}/reproduce)
  set_tests_properties(experiments.reduced_pipeline PROPERTIES TIMEOUT 600 LABELS pipeline)
endif()

# Sweeps on a real batch engine: a single-node Slurm brought up on loopback, a job array of
# shards, one killed and resumed (tests/slurm/slurm_sweep.sh; skipped, saying why, where
# Slurm cannot start).
if(VMCS_BUILD_APPS AND NOT VMCS_SANITIZE)
  add_test(NAME slurm.sweep_job_array COMMAND bash ${PROJECT_SOURCE_DIR}/tests/slurm/slurm_sweep.sh $<TARGET_FILE:vmcs>)
  set_tests_properties(slurm.sweep_job_array PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
endif()

# Golden outputs: the shipped scenarios and a small sweep must write exactly what they
# wrote when tests/golden/outputs.json was made (refactors must not change results).
# Regenerate with scripts/golden_outputs.py --write when a change is meant to alter them.
if(TARGET vmcs)
  add_test(NAME golden.outputs
    COMMAND ${VMCS_SCRIPTS_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/golden_outputs.py
            --vmcs $<TARGET_FILE:vmcs> --check ${PROJECT_SOURCE_DIR}/tests/golden/outputs.json)
  set_tests_properties(golden.outputs PROPERTIES TIMEOUT 300)
endif()

# Style and static analysis of our own sources (.clang-format, .clang-tidy; scripts/lint.sh).
find_program(VMCS_CLANG_FORMAT clang-format)
find_program(VMCS_RUN_CLANG_TIDY run-clang-tidy)
if(VMCS_CLANG_FORMAT)
  add_test(NAME lint.format COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/lint.sh format)
endif()
if(VMCS_RUN_CLANG_TIDY AND NOT VMCS_SANITIZE)
  add_test(NAME lint.tidy COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/lint.sh tidy ${CMAKE_BINARY_DIR})
  # Started first and beside the other tests (COST), not alone at the end: it is the longest.
  set_tests_properties(lint.tidy PROPERTIES TIMEOUT 1200 COST 1000)
endif()
