# What the tests share: scratch folders, running programs with a deadline,
# reading results (JSON, csv_sink CSV), running a graph in this process,
# and the plugins made for the tests. Every test links it
# (driftflow_add_test), so this folder is added before the others and
# whatever DRIFTFLOW_ONLY selects.

# Plugins made for the tests: good ones in test_plugins/, broken ones in
# bad_plugins/ (kept apart so the good folder loads without warnings);
# tests find them as TEST_PLUGIN_DIR and BAD_PLUGIN_DIR (tests/CMakeLists.txt)
# and depend on driftflow_test_plugins.
set(test_plugin_dir ${CMAKE_CURRENT_BINARY_DIR}/test_plugins)
set(bad_plugin_dir ${CMAKE_CURRENT_BINARY_DIR}/bad_plugins)
add_custom_target(driftflow_test_plugins)
function(driftflow_test_plugin name dir)
  add_library(${name} MODULE plugins/${name}.cpp)
  set_target_properties(${name} PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${dir}
    CXX_VISIBILITY_PRESET hidden)
  target_link_libraries(${name} PRIVATE driftflow::driftflow)
  driftflow_warnings(${name})
  add_dependencies(driftflow_test_plugins ${name})
endfunction()
foreach(name counter_source fault_filter model_source nan_filter)
  driftflow_test_plugin(${name} ${test_plugin_dir})
endforeach()
foreach(name wrong_abi no_abi no_factory)
  driftflow_test_plugin(${name} ${bad_plugin_dir})
endforeach()

add_library(driftflow_test_support STATIC
  scratch_dir.cpp process.cpp files.cpp in_process_graph.cpp thread_masks.cpp)
target_include_directories(driftflow_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(driftflow_test_support
  PUBLIC GTest::gtest driftflow::host nlohmann_json::nlohmann_json)
target_compile_definitions(driftflow_test_support PRIVATE ${DRIFTFLOW_TEST_DEFINITIONS})
driftflow_warnings(driftflow_test_support)
