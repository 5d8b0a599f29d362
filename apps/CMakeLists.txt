find_package(CLI11 REQUIRED)
find_package(octomap REQUIRED)
find_package(Boost 1.74 REQUIRED)  # header-only parts (base64 iterators)
add_executable(vmcs vmcs/main.cpp vmcs/commands.cpp vmcs/cmd_run.cpp vmcs/cmd_bench.cpp vmcs/cmd_map.cpp vmcs/cmd_plan.cpp
                    vmcs/cmd_sweep.cpp vmcs/cmd_view.cpp vmcs/cmd_serve.cpp)
target_link_libraries(vmcs PRIVATE vmcs::service vmcs::baselines vmcs::experiments CLI11::CLI11 nlohmann_json::nlohmann_json octomap Boost::headers)
vmcs_set_warnings(vmcs)
vmcs_enable_lto(vmcs)
set_target_properties(vmcs PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")  # shared-library builds
install(TARGETS vmcs RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# ---- data files 'vmcs render' and 'vmcs replay' use, in share/vmcs beside bin/ (build and install trees)
set(VMCS_SHARE_DIR "${CMAKE_BINARY_DIR}/share/vmcs")
# The renderer, and beside it the Python package's recording reader (python/vmcs/recording.py,
# its one source) as vmcs_recording.py: `vmcs render` runs the script with no PYTHONPATH, and
# the script imports the reader from its own folder (apps/render/vmcs_render.py).
set(vmcs_share_outputs)
foreach(pair IN ITEMS "${CMAKE_CURRENT_SOURCE_DIR}/render/vmcs_render.py|vmcs_render.py"
                      "${PROJECT_SOURCE_DIR}/python/vmcs/recording.py|vmcs_recording.py")
  string(REPLACE "|" ";" pair "${pair}")
  list(GET pair 0 src)
  list(GET pair 1 name)
  add_custom_command(OUTPUT "${VMCS_SHARE_DIR}/python/${name}"
    COMMAND ${CMAKE_COMMAND} -E copy "${src}" "${VMCS_SHARE_DIR}/python/${name}"
    DEPENDS "${src}" VERBATIM)
  list(APPEND vmcs_share_outputs "${VMCS_SHARE_DIR}/python/${name}")
  install(FILES "${src}" DESTINATION ${CMAKE_INSTALL_DATADIR}/vmcs/python RENAME "${name}")
endforeach()

# Shipped maps, example scenarios and experiment files, which the CLI finds by name
# ('vmcs run forest', 'vmcs sweep fig8', 'vmcs plan --map urban'). The layout keeps the
# files' relative paths (../../maps/forest.bt, ../scenarios/default.yaml) valid. The *-real
# files are left out: they name the map in ../shared, which is not part of the project.
file(GLOB vmcs_example_scenarios CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/docs/scenarios/*.yaml")
file(GLOB vmcs_example_experiments CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/docs/experiments/*.yaml")
list(FILTER vmcs_example_experiments EXCLUDE REGEX "-real\\.yaml$")
function(vmcs_ship folder)
  foreach(src IN LISTS ARGN)
    get_filename_component(name "${src}" NAME)
    add_custom_command(OUTPUT "${VMCS_SHARE_DIR}/${folder}/${name}"
      COMMAND ${CMAKE_COMMAND} -E copy "${src}" "${VMCS_SHARE_DIR}/${folder}/${name}"
      DEPENDS "${src}" VERBATIM)
    list(APPEND vmcs_share_outputs "${VMCS_SHARE_DIR}/${folder}/${name}")
  endforeach()
  set(vmcs_share_outputs "${vmcs_share_outputs}" PARENT_SCOPE)
  install(FILES ${ARGN} DESTINATION ${CMAKE_INSTALL_DATADIR}/vmcs/${folder})
endfunction()
set(vmcs_maps "${PROJECT_SOURCE_DIR}/maps")
vmcs_ship(maps "${vmcs_maps}/forest.bt" "${vmcs_maps}/urban.bt" "${vmcs_maps}/boxes.bt" "${vmcs_maps}/forest.yaml"
          "${vmcs_maps}/urban.yaml" "${vmcs_maps}/boxes.yaml")
vmcs_ship(examples/scenarios ${vmcs_example_scenarios})
vmcs_ship(examples/experiments ${vmcs_example_experiments})

# The replay viewer: our viewer.js + three.js (npm, pinned in package-lock.json) bundled by
# esbuild into one script that 'vmcs replay' inlines into each page. npm packages are
# installed by scripts/install-deps.sh (npm ci), never downloaded during the build.
option(VMCS_BUILD_REPLAY "Bundle the three.js replay viewer (needs Node.js and 'npm ci' in apps/replay)" ON)
if(VMCS_BUILD_REPLAY)
  set(replay_dir "${CMAKE_CURRENT_SOURCE_DIR}/replay")
  find_program(VMCS_NODE node REQUIRED)
  if(NOT EXISTS "${replay_dir}/node_modules/esbuild/package.json" OR NOT EXISTS "${replay_dir}/node_modules/three/package.json")
    message(FATAL_ERROR "vmcs: the replay viewer needs its npm packages: run scripts/install-deps.sh "
                        "(or 'npm ci --prefix apps/replay'), or configure with -DVMCS_BUILD_REPLAY=OFF")
  endif()
  add_custom_command(OUTPUT "${VMCS_SHARE_DIR}/replay/replay-viewer.js"
    COMMAND "${VMCS_NODE}" "${replay_dir}/build.mjs" "${VMCS_SHARE_DIR}/replay/replay-viewer.js"
    DEPENDS "${replay_dir}/src/viewer.js" "${replay_dir}/build.mjs" "${replay_dir}/package-lock.json"
    COMMENT "Bundling the replay viewer (three.js)" VERBATIM)
  add_custom_command(OUTPUT "${VMCS_SHARE_DIR}/replay/replay.html"
    COMMAND ${CMAKE_COMMAND} -E copy "${replay_dir}/src/replay.html" "${VMCS_SHARE_DIR}/replay/replay.html"
    DEPENDS "${replay_dir}/src/replay.html" VERBATIM)
  list(APPEND vmcs_share_outputs "${VMCS_SHARE_DIR}/replay/replay-viewer.js" "${VMCS_SHARE_DIR}/replay/replay.html")
  install(FILES "${VMCS_SHARE_DIR}/replay/replay-viewer.js" "${replay_dir}/src/replay.html"
          DESTINATION ${CMAKE_INSTALL_DATADIR}/vmcs/replay)
endif()
add_custom_target(vmcs_share ALL DEPENDS ${vmcs_share_outputs})
add_dependencies(vmcs vmcs_share)
