# libFuzzer harnesses (VMCS_FUZZ=ON, clang only). Each is a target fuzz_NAME with a seed
# corpus in fuzz/corpus/NAME; `scripts/fuzz.sh` runs them for a bounded time, and ctest
# replays each seed corpus (fuzz.NAME.corpus) as a regression test.
set(VMCS_FUZZERS map cloud scenario experiment recording results)
if(TARGET vmcs::service)  # the service's router (built with the apps)
  list(APPEND VMCS_FUZZERS http)
endif()
set(fuzz_deps_map vmcs::mapping)
set(fuzz_deps_cloud vmcs::mapping octomap)
set(fuzz_deps_scenario vmcs::baselines)
set(fuzz_deps_experiment vmcs::experiments vmcs::baselines)
set(fuzz_deps_recording vmcs::swarm)
set(fuzz_deps_results vmcs::experiments)
set(fuzz_deps_http vmcs::service octomap)
foreach(name IN LISTS VMCS_FUZZERS)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${fuzz_deps_${name}})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  if(VMCS_BUILD_TESTS)
    add_test(NAME fuzz.${name}.corpus
             COMMAND fuzz_${name} -runs=0 "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}")
    set_tests_properties(fuzz.${name}.corpus PROPERTIES TIMEOUT 600 LABELS unit
                         ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1;LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp")
  endif()
endforeach()
