driftflow_add_test(test_framework
  SOURCES registry_test.cpp params_test.cpp graph_validation_test.cpp engine_test.cpp
          units_test.cpp state_test.cpp
  LIBS driftflow::host)
add_dependencies(test_framework driftflow_test_plugins file_source csv_sink null_sink)

driftflow_add_test(test_cli SOURCES cli_test.cpp LIBS driftflow::host)
add_dependencies(test_cli driftflow_cli driftflow_test_plugins file_source csv_sink null_sink)

# The plugin API as an installed package: install, build the example plugin
# out of tree, run it. Skipped under sanitizers (the example is built
# without them and could not load into a sanitized host).
if(NOT DRIFTFLOW_SANITIZE AND NOT DRIFTFLOW_TSAN)
  add_test(NAME OutOfTreePlugin.BuildsAgainstInstalledPackage
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/out_of_tree_plugin.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/out_of_tree)
  set_tests_properties(OutOfTreePlugin.BuildsAgainstInstalledPackage PROPERTIES TIMEOUT 300)
endif()
