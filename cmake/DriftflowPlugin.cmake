# driftflow_add_plugin(NAME SOURCES src... [LIBS libs...])
#   Builds plugins/<NAME> as a MODULE library named <NAME>.so in the plugin
#   folder of the build tree and installs it beside the other plugins.
#   LIBS are linked privately (the plugin's core, Eigen, ...).
function(driftflow_add_plugin name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_library(${name} MODULE ${ARG_SOURCES})
  set_target_properties(${name} PROPERTIES PREFIX "" OUTPUT_NAME ${name}
    LIBRARY_OUTPUT_DIRECTORY "${DRIFTFLOW_BUILD_PLUGIN_DIR}"
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_link_libraries(${name} PRIVATE driftflow::driftflow ${ARG_LIBS})
  driftflow_warnings(${name})
  install(TARGETS ${name} LIBRARY DESTINATION "${DRIFTFLOW_INSTALL_PLUGIN_DIR}")
endfunction()

# driftflow_add_core(NAME SOURCES src... [LIBS libs...])
#   The framework-free algorithm of a plugin, as a static library that the
#   plugin adapter, the tests and the benchmarks link.
function(driftflow_add_core name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
  target_link_libraries(${name} PUBLIC ${ARG_LIBS})
  driftflow_warnings(${name})
endfunction()
