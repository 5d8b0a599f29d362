# Proves find_package(vmcs) works: install this build into a scratch prefix, then
# configure, build and run an outside project against it.
# The installed Python package too (a sanitized module would need the runtime preloaded).
set(vmcs_check_python OFF)
if(TARGET vmcs_python_core AND NOT VMCS_SANITIZE)
  set(vmcs_check_python ON)
endif()
add_test(NAME consumer.find_package
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${CMAKE_BINARY_DIR}
    -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/project
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
    -DCONFIG=$<CONFIG>
    -DCONSUMER_SANITIZE=${VMCS_SANITIZE}
    -DCHECK_CLI=ON
    -DCHECK_PYTHON=${vmcs_check_python}
    -DPYTHON=${VMCS_PYTHON}
    "-DPYTHON_DIR=${VMCS_PYTHON_INSTALL_DIR}"
    -DPROJECT_DIR=${PROJECT_SOURCE_DIR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(consumer.find_package PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE LABELS toolchain)

# The same with clang and no LTO: the installed static libraries are usable by a consumer
# that cannot read GCC's LTO bytecode (they are built with -ffat-lto-objects).
find_program(VMCS_CLANGXX clang++)
if(VMCS_CLANGXX AND NOT VMCS_SANITIZE)  # GCC's sanitizer runtimes are not clang's
  add_test(NAME consumer.find_package_clang_no_lto
    COMMAND ${CMAKE_COMMAND}
      -DBUILD_DIR=${CMAKE_BINARY_DIR}
      -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/project
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work-clang
      -DCONFIG=$<CONFIG>
      -DCONSUMER_CXX=${VMCS_CLANGXX}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
  set_tests_properties(consumer.find_package_clang_no_lto PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE
                       LABELS toolchain)
endif()
