if(TARGET vmcs)
  add_executable(test_cli test_cli.cpp)
  target_link_libraries(test_cli PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(test_cli PRIVATE VMCS_EXE="$<TARGET_FILE:vmcs>" VMCS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_features(test_cli PRIVATE cxx_std_20)  # the libraries it does not link would bring it
  add_dependencies(test_cli vmcs)
  vmcs_set_warnings(test_cli)
  vmcs_discover_tests(test_cli "cli." process)
endif()

# Renders, videos, the recording reader and the replay page, driven through the CLI.
if(TARGET vmcs)
  find_program(VMCS_TEST_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)  # Debian's, with python3-matplotlib
  add_test(NAME render.stills_video_reader
    COMMAND ${VMCS_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/render/test_render.py
            $<TARGET_FILE:vmcs> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/render)
  # The reader is the package's vmcs.recording (VMCS_TEST_PYTHONPATH, tests/CMakeLists.txt);
  # `vmcs render` runs the renderer with the copy of it shipped beside it in share/vmcs/python.
  set(vmcs_render_env "PYTHONPATH=${VMCS_TEST_PYTHONPATH}" "PYTHONDONTWRITEBYTECODE=1")
  if(NOT VMCS_BUILD_REPLAY)  # no replay page was built: its cases are skipped, not failed
    list(APPEND vmcs_render_env "VMCS_TEST_NO_REPLAY=1")
  endif()
  set_tests_properties(render.stills_video_reader PROPERTIES TIMEOUT 300 LABELS process
                       ENVIRONMENT "${vmcs_render_env}")
  if(VMCS_BUILD_REPLAY)
    add_test(NAME replay.headless_chromium
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replay/run_browser_test.sh
              $<TARGET_FILE:vmcs> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/replay)
    set_tests_properties(replay.headless_chromium PROPERTIES TIMEOUT 300 LABELS pipeline)
  endif()
endif()
