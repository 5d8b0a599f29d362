# Strict warnings on vmcs's own targets only (never on dependencies or consumers).
function(vmcs_set_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
      -Wno-sign-conversion -Wnon-virtual-dtor -Woverloaded-virtual)
    # We never read errno from math functions; this lets sqrt/exp inline in hot loops.
    target_compile_options(${target} PRIVATE -fno-math-errno)
    if(VMCS_WARNINGS_AS_ERRORS)
      target_compile_options(${target} PRIVATE -Werror)
    endif()
  endif()
endfunction()

# Link-time optimisation on @p target where VMCS_ENABLE_LTO found it supported (optimised
# builds only). A static library also keeps machine code beside the GCC bytecode, so the test
# programs, which are not optimised at link time, and consumers using another compiler (clang)
# link it as well.
function(vmcs_enable_lto target)
  if(NOT VMCS_LTO_ACTIVE)
    return()
  endif()
  set_target_properties(${target} PROPERTIES INTERPROCEDURAL_OPTIMIZATION_RELEASE ON
                                             INTERPROCEDURAL_OPTIMIZATION_RELWITHDEBINFO ON)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "STATIC_LIBRARY" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-ffat-lto-objects>)
  endif()
endfunction()

# One library per module: vmcs_add_module(name SOURCES ... PUBLIC_DEPS ... PRIVATE_DEPS ...)
function(vmcs_add_module name)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(vmcs_${name} ${M_SOURCES})
  add_library(vmcs::${name} ALIAS vmcs_${name})
  # Installed shared libraries find each other beside themselves.
  set_target_properties(vmcs_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME vmcs_${name}
    POSITION_INDEPENDENT_CODE ON INSTALL_RPATH "$ORIGIN")
  target_compile_features(vmcs_${name} PUBLIC cxx_std_20)
  target_include_directories(vmcs_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(vmcs_${name} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS})
  vmcs_set_warnings(vmcs_${name})
  vmcs_enable_lto(vmcs_${name})
  install(TARGETS vmcs_${name} EXPORT vmcsTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
