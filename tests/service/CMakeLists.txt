# The planning service: a real server on an ephemeral loopback port per test (test_server.cpp),
# and `vmcs serve` as a process: SIGTERM while busy, restart, the Python client (test_serve.py).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(SQLite3 REQUIRED)
add_executable(test_service test_server.cpp test_hardening.cpp)
target_link_libraries(test_service PRIVATE vmcs::service PkgConfig::HTTPLIB SQLite::SQLite3 GTest::gtest_main)
target_compile_definitions(test_service PRIVATE VMCS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vmcs_set_warnings(test_service)
vmcs_discover_tests(test_service "service." unit)

find_program(VMCS_SERVICE_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)  # Debian's, with python3-requests
add_test(NAME service.process
  COMMAND ${VMCS_SERVICE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_serve.py $<TARGET_FILE:vmcs> ${PROJECT_SOURCE_DIR})
set(vmcs_serve_env "PYTHONPATH=${PROJECT_SOURCE_DIR}/scripts" "PYTHONDONTWRITEBYTECODE=1")  # scripts/vmcs_client.py
if(VMCS_SANITIZE)  # OMPL's known leaks at exit
  list(APPEND vmcs_serve_env "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp")
endif()
set_tests_properties(service.process PROPERTIES TIMEOUT 300 LABELS process ENVIRONMENT "${vmcs_serve_env}")
