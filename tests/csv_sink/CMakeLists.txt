# csv_sink through the driftflow executable: file_source -> csv_sink.
driftflow_add_test(test_csv_sink SOURCES csv_format_test.cpp)
add_dependencies(test_csv_sink driftflow_cli file_source csv_sink)
