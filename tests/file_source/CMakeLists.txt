# The readers (CSV, binary) and the plugin's errors through a graph.
driftflow_add_test(test_file_source SOURCES file_source_test.cpp LIBS file_source_core)
foreach(plugin file_source null_sink)
  if(TARGET ${plugin})
    add_dependencies(test_file_source ${plugin})
  endif()
endforeach()
