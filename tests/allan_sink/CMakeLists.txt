driftflow_add_test(test_allan_sink
  SOURCES allan_reference_test.cpp allan_closed_form_test.cpp allan_summary_test.cpp
          noise_fit_test.cpp
          allan_cli_test.cpp
  LIBS allan_sink_core nlohmann_json::nlohmann_json)
# The end-to-end tests run the driftflow executable with these plugins.
add_dependencies(test_allan_sink driftflow_cli allan_sink file_source)
