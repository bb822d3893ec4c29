driftflow_add_test(test_allan_sink
  SOURCES allan_reference_test.cpp allan_closed_form_test.cpp allan_summary_test.cpp
          noise_fit_test.cpp sink_state_test.cpp
          allan_cli_test.cpp
  LIBS allan_sink_core nlohmann_json::nlohmann_json)
# The bias-instability test simulates its record with the simulator's core.
if(TARGET mems_sim_source_core)
  driftflow_add_test(test_noise_fit_bias SOURCES noise_fit_bias_test.cpp
    LIBS allan_sink_core mems_sim_source_core)
endif()
# The end-to-end tests run the driftflow executable with these plugins.
add_dependencies(test_allan_sink driftflow_cli allan_sink file_source)

# Kalibr reads its imu.yaml with PyYAML; the test reads ours back the same
# way. Debian's interpreter first: a python3 elsewhere on PATH may lack yaml.
find_program(DRIFTFLOW_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(DRIFTFLOW_PYTHON3 python3 REQUIRED)
driftflow_add_test(test_imu_noise_cli SOURCES imu_noise_cli_test.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(test_imu_noise_cli PRIVATE DRIFTFLOW_PYTHON3="${DRIFTFLOW_PYTHON3}")
add_dependencies(test_imu_noise_cli driftflow_cli allan_sink file_source mems_sim_source)
