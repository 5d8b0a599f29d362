# The planning service: a real server on an ephemeral loopback port per test (test_server.cpp),
# and `vmcs serve` as a process: SIGTERM while busy, restart, the Python client (test_serve.py).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(SQLite3 REQUIRED)
add_executable(test_service test_server.cpp test_hardening.cpp)
target_link_libraries(test_service PRIVATE vmcs::service PkgConfig::HTTPLIB SQLite::SQLite3 GTest::gtest_main)
target_compile_definitions(test_service PRIVATE VMCS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vmcs_set_warnings(test_service)
gtest_discover_tests(test_service TEST_PREFIX "service." ${VMCS_SANITIZER_TEST_PROPERTIES})

find_program(VMCS_SERVICE_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)  # Debian's, with python3-requests
add_test(NAME service.process
  COMMAND ${VMCS_SERVICE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_serve.py $<TARGET_FILE:vmcs> ${PROJECT_SOURCE_DIR})
set_tests_properties(service.process PROPERTIES TIMEOUT 300)
if(VMCS_SANITIZE)
  set_tests_properties(service.process PROPERTIES ENVIRONMENT  # OMPL's known leaks at exit
    "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp")
endif()
