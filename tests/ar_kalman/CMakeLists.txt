driftflow_add_test(test_ar_kalman SOURCES scalar_filter_test.cpp optimality_test.cpp
  companion_test.cpp estimation_test.cpp white_state_test.cpp model_reading_test.cpp
  checkpoint_test.cpp LIBS ar_kalman_core ar_kalman_checkpoint mems_sim_source_core)
# Its own executable: it replaces the global operator new to count allocations.
driftflow_add_test(test_ar_kalman_alloc SOURCES no_allocation_test.cpp LIBS ar_kalman_core)
# End to end through the CLI: needs the executable and the graph's plugins built.
driftflow_add_test(test_static_drift_graph SOURCES static_drift_graph_test.cpp
  static_drift_regression_test.cpp model_port_graph_test.cpp
  LIBS ar_kalman_core nlohmann_json::nlohmann_json)
add_dependencies(test_static_drift_graph driftflow_cli file_source centering ar_kalman
  allan_sink csv_sink mems_sim_source model_identifier)
# The live graph with the serial emulator: only where serial_source (and so
# the emulator) is built.
if(TARGET driftflow_serial_emulator)
  driftflow_add_test(test_ar_kalman_live SOURCES white_live_graph_test.cpp
    LIBS nlohmann_json::nlohmann_json)
  add_dependencies(test_ar_kalman_live driftflow_cli driftflow_serial_emulator serial_source
    centering model_identifier ar_kalman allan_sink csv_sink)
endif()
