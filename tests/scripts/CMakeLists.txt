# The statistics and verdict scripts (scripts/vmcs_stats.py, scripts/vmcs_claims.py,
# scripts/plot_results.py) on synthetic data: no vmcs binary needed, a few seconds each.
find_program(VMCS_SCRIPTS_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)  # Debian's: numpy, scipy, statsmodels, matplotlib
add_test(NAME scripts.stats
  COMMAND ${VMCS_SCRIPTS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_stats.py ${PROJECT_SOURCE_DIR})
add_test(NAME scripts.claims
  COMMAND ${VMCS_SCRIPTS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_claims.py ${PROJECT_SOURCE_DIR})
set_tests_properties(scripts.stats scripts.claims PROPERTIES TIMEOUT 120)

# The calibration study end to end on two trials (needs the vmcs binary and Optuna).
if(TARGET vmcs)
  add_test(NAME scripts.calibrate
    COMMAND ${VMCS_SCRIPTS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_calibrate.py
            $<TARGET_FILE:vmcs> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/calibrate)
  set_tests_properties(scripts.calibrate PROPERTIES TIMEOUT 300 LABELS pipeline)
endif()

# The soak of the planning service (docs/performance.md): its arithmetic, and 4 s end to end.
if(TARGET vmcs)
  add_test(NAME scripts.soak
    COMMAND ${VMCS_SCRIPTS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_soak.py
            ${PROJECT_SOURCE_DIR} $<TARGET_FILE:vmcs> ${CMAKE_CURRENT_BINARY_DIR}/soak)
  set_tests_properties(scripts.soak PROPERTIES TIMEOUT 300)
endif()
