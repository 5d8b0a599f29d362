find_package(GTest REQUIRED)
include(GoogleTest)
# Labels (CONTRIBUTING.md, "Test loops"); every test carries one or more of them, and
# toolchain.labels fails when one carries none, so no test escapes a job that selects by label:
#   unit      in-process tests of one module (gtest), a few seconds in all per module
#   golden    the golden outputs (tests/golden)
#   process   tests that start the vmcs binary (the CLI, `vmcs serve`, renders)
#   slow      single tests of half a minute or more (many seeded missions)
#   python    the Python package's pytest files
#   pipeline  end-to-end runs of scripts over the CLI (the reduced reproduction, the
#             calibration study, the replay page in a browser), minutes long
#   lint      clang-format and clang-tidy over our sources
#   toolchain find_package(vmcs) from outside, and this label check
#   slurm     sweeps on a real batch engine
# The sanitizer job (scripts/ci-sanitizers.sh) runs `-L 'unit|golden|process|python'`: not
# pipeline (the C++ it reaches is what the CLI and render tests run there too, and under ASan it
# would take a large share of the CI budget), not slow (the same code as the unit tests, 20
# seeds over), not lint or toolchain (nothing sanitized in them).
# Under VMCS_SANITIZE the tests that reach OMPL run with its known leaks suppressed
# (tests/lsan.supp).
set(VMCS_SANITIZER_TEST_ENV)
if(VMCS_SANITIZE)
  set(VMCS_SANITIZER_TEST_ENV ENVIRONMENT
      "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp;UBSAN_OPTIONS=print_stacktrace=1")
endif()
# vmcs_discover_tests(TARGET PREFIX LABEL [SLOW name ...]): the gtest cases of TARGET as
# PREFIX<suite>.<case> with LABEL, except those named after SLOW (gtest names, Suite.Case),
# which carry `slow` instead.
function(vmcs_discover_tests target prefix label)
  cmake_parse_arguments(arg "" "" "SLOW" ${ARGN})
  if(arg_SLOW)
    list(JOIN arg_SLOW ":" slow)
    gtest_discover_tests(${target} TEST_PREFIX "${prefix}" TEST_FILTER "-${slow}" DISCOVERY_TIMEOUT 30
                         PROPERTIES LABELS ${label} ${VMCS_SANITIZER_TEST_ENV})
    gtest_discover_tests(${target} TEST_PREFIX "${prefix}" TEST_FILTER "${slow}" DISCOVERY_TIMEOUT 30
                         PROPERTIES LABELS slow ${VMCS_SANITIZER_TEST_ENV})
  else()
    gtest_discover_tests(${target} TEST_PREFIX "${prefix}" DISCOVERY_TIMEOUT 30
                         PROPERTIES LABELS ${label} ${VMCS_SANITIZER_TEST_ENV})
  endif()
endfunction()
# Where the Python tests outside tests/python import the vmcs package from: the package
# assembled in build/python, or, in a build without it (VMCS_BUILD_PYTHON=OFF, sanitizers),
# the source tree's python/ (the analysis modules and the recording reader are pure Python and
# load the compiled extension only when a name needs it).
if(TARGET vmcs_python)
  set(VMCS_TEST_PYTHONPATH "${CMAKE_BINARY_DIR}/python")
else()
  set(VMCS_TEST_PYTHONPATH "${PROJECT_SOURCE_DIR}/python")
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
  set_tests_properties(slurm.sweep_job_array PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE
                       LABELS slurm)
endif()

# Golden outputs: the shipped scenarios and a small sweep must write exactly what they
# wrote when tests/golden/outputs.json was made (refactors must not change results).
# Regenerate with scripts/golden_outputs.py --write when a change is meant to alter them.
if(TARGET vmcs)
  add_test(NAME golden.outputs
    COMMAND ${VMCS_SCRIPTS_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/golden_outputs.py
            --vmcs $<TARGET_FILE:vmcs> --check ${PROJECT_SOURCE_DIR}/tests/golden/outputs.json)
  set_tests_properties(golden.outputs PROPERTIES TIMEOUT 300 LABELS golden)
endif()

# Style and static analysis of our own sources (.clang-format, .clang-tidy; scripts/lint.sh).
find_program(VMCS_CLANG_FORMAT clang-format)
find_program(VMCS_RUN_CLANG_TIDY run-clang-tidy)
if(VMCS_CLANG_FORMAT)
  add_test(NAME lint.format COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/lint.sh format)
  set_tests_properties(lint.format PROPERTIES LABELS lint)
endif()
if(VMCS_RUN_CLANG_TIDY AND NOT VMCS_SANITIZE)
  add_test(NAME lint.tidy COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/lint.sh tidy ${CMAKE_BINARY_DIR})
  # Started first and beside the other tests (COST), not alone at the end: it is the longest.
  set_tests_properties(lint.tidy PROPERTIES TIMEOUT 1200 COST 1000 LABELS lint)
endif()

# Every test has a label (see the list at the top), so selecting by label leaves none out.
find_program(VMCS_LABELS_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME toolchain.labels
  COMMAND ${VMCS_LABELS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_labels.py ${CMAKE_CTEST_COMMAND} ${CMAKE_BINARY_DIR})
set_tests_properties(toolchain.labels PROPERTIES LABELS toolchain TIMEOUT 120)
add_test(NAME toolchain.layers COMMAND ${VMCS_LABELS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py ${PROJECT_SOURCE_DIR})
set_tests_properties(toolchain.layers PROPERTIES LABELS "toolchain;unit" TIMEOUT 60)
