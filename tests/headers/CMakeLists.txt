# Every public header compiles on its own, included first in a translation unit (it
# includes what it uses) and twice (its include guard holds). A header that does not
# fails the build, so CI sees it.
set(vmcs_header_units)
foreach(module mapping swarm baselines experiments)
  file(GLOB headers CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/${module}/include/vmcs/${module}/*.hpp")
  foreach(h IN LISTS headers)
    get_filename_component(name "${h}" NAME_WE)
    set(unit "${CMAKE_CURRENT_BINARY_DIR}/alone_${module}_${name}.cpp")
    file(CONFIGURE OUTPUT "${unit}" CONTENT "#include \"vmcs/${module}/${name}.hpp\"\n#include \"vmcs/${module}/${name}.hpp\"\n")
    list(APPEND vmcs_header_units "${unit}")
  endforeach()
endforeach()
add_library(test_headers_alone OBJECT ${vmcs_header_units})
target_link_libraries(test_headers_alone PRIVATE vmcs::baselines vmcs::experiments)
vmcs_set_warnings(test_headers_alone)
