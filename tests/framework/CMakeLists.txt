# Plugins made for the tests: good ones in test_plugins/, broken ones in
# bad_plugins/ (kept apart so the good folder loads without warnings).
set(test_plugin_dir ${CMAKE_CURRENT_BINARY_DIR}/test_plugins)
set(bad_plugin_dir ${CMAKE_CURRENT_BINARY_DIR}/bad_plugins)
function(framework_test_plugin name dir)
  add_library(${name} MODULE plugins/${name}.cpp)
  set_target_properties(${name} PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${dir}
    CXX_VISIBILITY_PRESET hidden)
  target_link_libraries(${name} PRIVATE driftflow::driftflow)
  driftflow_warnings(${name})
endfunction()
foreach(name counter_source fault_filter model_source)
  framework_test_plugin(${name} ${test_plugin_dir})
endforeach()
foreach(name wrong_abi no_abi no_factory)
  framework_test_plugin(${name} ${bad_plugin_dir})
endforeach()

driftflow_add_test(test_framework
  SOURCES registry_test.cpp params_test.cpp graph_validation_test.cpp engine_test.cpp
          file_source_test.cpp test_support.cpp
  LIBS driftflow::host file_source_core)
target_compile_definitions(test_framework PRIVATE
  TEST_PLUGIN_DIR="${test_plugin_dir}" BAD_PLUGIN_DIR="${bad_plugin_dir}")
add_dependencies(test_framework counter_source fault_filter model_source wrong_abi no_abi
  no_factory file_source csv_sink null_sink)

driftflow_add_test(test_cli SOURCES cli_test.cpp test_support.cpp LIBS driftflow::host)
target_compile_definitions(test_cli PRIVATE
  TEST_PLUGIN_DIR="${test_plugin_dir}" BAD_PLUGIN_DIR="${bad_plugin_dir}")
add_dependencies(test_cli driftflow_cli counter_source fault_filter model_source file_source
  csv_sink null_sink)

# The plugin API as an installed package: install, build the example plugin
# out of tree, run it. Skipped under sanitizers (the example is built
# without them and could not load into a sanitized host).
if(NOT DRIFTFLOW_SANITIZE AND NOT DRIFTFLOW_TSAN)
  add_test(NAME OutOfTreePlugin.BuildsAgainstInstalledPackage
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/out_of_tree_plugin.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/out_of_tree)
  set_tests_properties(OutOfTreePlugin.BuildsAgainstInstalledPackage PROPERTIES TIMEOUT 300)
endif()
