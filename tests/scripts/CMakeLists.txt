# The analysis modules of the Python package (vmcs.stats, vmcs.results, vmcs.claims, and
# vmcs.report through scripts/plot_results.py) on synthetic data: no vmcs binary and no
# compiled extension needed, a few seconds each. The package comes from VMCS_TEST_PYTHONPATH
# (tests/CMakeLists.txt: build/python, else the source tree's python/).
find_program(VMCS_SCRIPTS_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)  # Debian's: numpy, scipy, statsmodels, matplotlib
add_test(NAME scripts.stats
  COMMAND ${VMCS_SCRIPTS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_stats.py ${PROJECT_SOURCE_DIR})
add_test(NAME scripts.claims
  COMMAND ${VMCS_SCRIPTS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_claims.py ${PROJECT_SOURCE_DIR})
add_test(NAME scripts.results COMMAND ${VMCS_SCRIPTS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_results.py)
set_tests_properties(scripts.stats scripts.claims scripts.results PROPERTIES TIMEOUT 120 LABELS unit
  ENVIRONMENT "PYTHONPATH=${VMCS_TEST_PYTHONPATH};PYTHONDONTWRITEBYTECODE=1")

# The calibration study end to end on two trials: its sweeps run in-process (vmcs.sweep: the
# package with its compiled extension, from build/python), its robustness runs with the vmcs
# binary; needs Optuna. Not under sanitizers: the interpreter would load an instrumented
# extension without the sanitizer runtime (tests/python preloads it; this test is `pipeline`,
# which the sanitizer job leaves out anyway).
if(TARGET vmcs AND TARGET vmcs_python AND NOT VMCS_SANITIZE)
  add_test(NAME scripts.calibrate
    COMMAND ${VMCS_SCRIPTS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_calibrate.py
            $<TARGET_FILE:vmcs> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/calibrate)
  set_tests_properties(scripts.calibrate PROPERTIES TIMEOUT 300 LABELS pipeline
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1")
endif()

# The soak of the planning service (docs/performance.md): its arithmetic, and 4 s end to end.
# scripts/vmcs_soak.py is imported from scripts/ (PYTHONPATH).
if(TARGET vmcs)
  add_test(NAME scripts.soak
    COMMAND ${VMCS_SCRIPTS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_soak.py
            ${PROJECT_SOURCE_DIR} $<TARGET_FILE:vmcs> ${CMAKE_CURRENT_BINARY_DIR}/soak)
  set_tests_properties(scripts.soak PROPERTIES TIMEOUT 300 LABELS process
    ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/scripts;PYTHONDONTWRITEBYTECODE=1")
endif()

# The documented examples (scripts/check_docs.py, issue 39): docs/service.md's curl lines against a
# live `vmcs serve`, each getting a status the page allows; the outputs README.md and docs/ show
# (check-output blocks), some of them from the Python package: only where it is built, and not in
# the sanitizer builds (what the docs say does not change under ASan, and its Python would need the
# runtime preloaded; the service under ASan is service.process's).
if(TARGET vmcs AND TARGET vmcs_python_core AND NOT VMCS_SANITIZE)
  add_test(NAME docs.examples
    COMMAND ${VMCS_SCRIPTS_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/check_docs.py --vmcs $<TARGET_FILE:vmcs>
            --root ${PROJECT_SOURCE_DIR})
  set_tests_properties(docs.examples PROPERTIES TIMEOUT 300 LABELS process)
endif()

# The map corpus (vmcs.corpus: clouds converted with `vmcs map convert`) fitted and run from
# the map alone, every VMCS scheme (docs/worlds.md, "The map corpus"). `slow`: in the suite, not
# in the sanitizer job (about 30 s here, minutes under ASan).
if(TARGET vmcs)
  add_test(NAME scripts.corpus
    COMMAND ${VMCS_SCRIPTS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_corpus.py
            ${PROJECT_SOURCE_DIR} $<TARGET_FILE:vmcs> ${CMAKE_CURRENT_BINARY_DIR}/corpus)
  set_tests_properties(scripts.corpus PROPERTIES TIMEOUT 600 LABELS slow
    ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/python;PYTHONDONTWRITEBYTECODE=1")
endif()
