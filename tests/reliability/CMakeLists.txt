# End-to-end bad-input tests (docs/reliability.md): the driftflow CLI on
# malformed graphs, faulty plugins, bad records, full disks and hostile
# network peers. Exit code, exact message, and that nothing already written
# is lost.
driftflow_add_test(test_reliability
  SOURCES bad_graph_cli_test.cpp plugin_fault_cli_test.cpp bad_record_cli_test.cpp
          output_fault_cli_test.cpp hostile_peer_test.cpp non_finite_cli_test.cpp
          param_property_test.cpp signal_cli_test.cpp validation_cli_test.cpp
          file_use_cli_test.cpp publish_cli_test.cpp provenance_cli_test.cpp
          unit_validation_cli_test.cpp
  LIBS driftflow::host)
# The test plugins (counter, fault injection, broken ABI) and the plugins
# of the graphs. centering and ar_kalman are optional (the constant-record
# chain test skips without them): build them too for the full table.
add_dependencies(test_reliability driftflow_cli driftflow_test_plugins file_source csv_sink
  null_sink mems_sim_source)
# The property test runs every bundled plugin that is built.
foreach(target centering ar_kalman model_identifier allan_sink resample pendulum_subtractor
    pendulum_plot serial_source combine array_source array_sink)
  if(TARGET ${target})
    add_dependencies(test_reliability ${target})
  endif()
endforeach()
