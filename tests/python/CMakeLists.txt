# The Python package's tests (pytest), one ctest per file, against the package assembled in
# build/python and the CLI built beside it (tests compare the two).
file(GLOB vmcs_pytests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.py")
foreach(f IN LISTS vmcs_pytests)
  get_filename_component(name "${f}" NAME_WE)
  string(REPLACE "test_" "" short "${name}")
  add_test(NAME python.${short}
    COMMAND ${VMCS_PYTHON} -m pytest -q -p no:cacheprovider "${f}"
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
  set_tests_properties(python.${short} PROPERTIES TIMEOUT 600 LABELS python
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;VMCS_BIN=$<TARGET_FILE:vmcs>;VMCS_SOURCE=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
endforeach()
