# The Python package's tests (pytest), one ctest per file, against the package assembled in
# build/python and the CLI built beside it (tests compare the two).
# Under ASan the interpreter is not instrumented: the runtime is preloaded, leaks are not
# reported (CPython keeps its objects to the end), and pymalloc is off so ASan sees each block.
set(vmcs_py_env)
if(VMCS_SANITIZE MATCHES "address")
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libclang_rt.asan-x86_64.so
                    OUTPUT_VARIABLE vmcs_asan_rt OUTPUT_STRIP_TRAILING_WHITESPACE)
  else()
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                    OUTPUT_VARIABLE vmcs_asan_rt OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libubsan.so
                    OUTPUT_VARIABLE vmcs_ubsan_rt OUTPUT_STRIP_TRAILING_WHITESPACE)
    string(APPEND vmcs_asan_rt ":${vmcs_ubsan_rt}")
  endif()
  set(vmcs_py_env "LD_PRELOAD=${vmcs_asan_rt}" "ASAN_OPTIONS=detect_leaks=0" "PYTHONMALLOC=malloc"
                  "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
endif()
set(vmcs_py_test_env "PYTHONPATH=${CMAKE_BINARY_DIR}/python" "VMCS_BIN=$<TARGET_FILE:vmcs>"
                     "VMCS_SOURCE=${PROJECT_SOURCE_DIR}" "PYTHONDONTWRITEBYTECODE=1" ${vmcs_py_env})
file(GLOB vmcs_pytests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.py")
foreach(f IN LISTS vmcs_pytests)
  get_filename_component(name "${f}" NAME_WE)
  string(REPLACE "test_" "" short "${name}")
  add_test(NAME python.${short}
    COMMAND ${VMCS_PYTHON} -m pytest -q -p no:cacheprovider "${f}"
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
  set_tests_properties(python.${short} PROPERTIES TIMEOUT 600 LABELS python
    ENVIRONMENT "${vmcs_py_test_env}")
endforeach()
