# The Python package `vmcs` (pybind11): python/vmcs/*.py around the extension module _vmcs,
# assembled in ${CMAKE_BINARY_DIR}/python (PYTHONPATH=build/python) and installed into the
# interpreter's site-packages by `cmake --install` (docs/python.md).
set(PYBIND11_FINDPYTHON ON)
set(Python_EXECUTABLE "${VMCS_PYTHON}")
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)

set(VMCS_PYTHON_PACKAGE_DIR "${CMAKE_BINARY_DIR}/python/vmcs")
pybind11_add_module(vmcs_python_core MODULE src/module.cpp src/simulation.cpp src/maps.cpp)
set_target_properties(vmcs_python_core PROPERTIES OUTPUT_NAME _vmcs
  LIBRARY_OUTPUT_DIRECTORY "${VMCS_PYTHON_PACKAGE_DIR}")
target_link_libraries(vmcs_python_core PRIVATE vmcs::experiments vmcs::baselines vmcs::swarm vmcs::mapping
                      octomap)
vmcs_set_warnings(vmcs_python_core)
vmcs_enable_lto(vmcs_python_core)
# pybind11's headers and the Python C API trip our stricter warnings.
target_compile_options(vmcs_python_core PRIVATE -Wno-shadow -Wno-old-style-cast -Wno-conversion
                       -Wno-sign-conversion -Wno-missing-declarations $<$<CXX_COMPILER_ID:GNU>:-Wno-useless-cast>)

# The pure-Python parts: the environment and agents, the recording reader (also shipped beside
# `vmcs render`'s script, apps/CMakeLists.txt) and the analysis (results, stats, claims, faults,
# report, calibration; they import without the compiled extension) and the map corpus.
set(vmcs_py_sources __init__.py env.py agents.py bench.py __main__.py recording.py results.py stats.py claims.py
                    faults.py report.py calibration.py corpus.py)
set(vmcs_py_outputs)
foreach(f IN LISTS vmcs_py_sources)
  add_custom_command(OUTPUT "${VMCS_PYTHON_PACKAGE_DIR}/${f}"
    COMMAND ${CMAKE_COMMAND} -E copy "${CMAKE_CURRENT_SOURCE_DIR}/vmcs/${f}" "${VMCS_PYTHON_PACKAGE_DIR}/${f}"
    DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/vmcs/${f}" VERBATIM)
  list(APPEND vmcs_py_outputs "${VMCS_PYTHON_PACKAGE_DIR}/${f}")
endforeach()
add_custom_target(vmcs_python ALL DEPENDS ${vmcs_py_outputs} vmcs_python_core)

# Where `cmake --install` puts the package: the interpreter's own platlib (site- or
# dist-packages) when it lies under the install prefix, else lib/pythonX.Y/site-packages there.
if(NOT DEFINED VMCS_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -c
      "import os, sys, sysconfig; p = sysconfig.get_path('platlib'); pre = os.path.abspath(sys.argv[1]); print(os.path.relpath(p, pre) if os.path.abspath(p).startswith(pre + os.sep) else 'lib/python%d.%d/site-packages' % sys.version_info[:2])"
      "${CMAKE_INSTALL_PREFIX}"
    OUTPUT_VARIABLE vmcs_py_dir OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(VMCS_PYTHON_INSTALL_DIR "${vmcs_py_dir}" CACHE STRING
      "Where the Python package is installed, relative to CMAKE_INSTALL_PREFIX")
endif()
install(TARGETS vmcs_python_core LIBRARY DESTINATION "${VMCS_PYTHON_INSTALL_DIR}/vmcs")
install(FILES ${vmcs_py_outputs} DESTINATION "${VMCS_PYTHON_INSTALL_DIR}/vmcs")
message(STATUS "vmcs: Python package for ${Python_EXECUTABLE} (${Python_VERSION}): build/python, "
               "installed to <prefix>/${VMCS_PYTHON_INSTALL_DIR}")
