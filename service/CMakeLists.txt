# The planning service (vmcs serve). Not part of the installed package: it is the server's
# implementation, used by apps/vmcs; other programs talk to it over HTTP (docs/service.md).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(SQLite3 REQUIRED)
# The HTTP transport: Boost.Beast and Boost.Asio (header-only; libboost-dev). cpp-httplib stays
# for the clients (the load benchmark, tests).
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
add_library(vmcs_service STATIC src/server.cpp src/router.cpp src/http_server.cpp src/map_store.cpp
                                src/mission_store.cpp src/metrics.cpp src/load_test.cpp)
add_library(vmcs::service ALIAS vmcs_service)
target_compile_features(vmcs_service PUBLIC cxx_std_20)
target_include_directories(vmcs_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(vmcs_service PUBLIC vmcs::baselines vmcs::experiments nlohmann_json::nlohmann_json
                      PRIVATE PkgConfig::HTTPLIB SQLite::SQLite3 Boost::headers Threads::Threads)
set_target_properties(vmcs_service PROPERTIES POSITION_INDEPENDENT_CODE ON)
vmcs_set_warnings(vmcs_service)
vmcs_enable_lto(vmcs_service)
