driftflow_add_test(test_mems_sim_source
  SOURCES mems_sim_test.cpp mems_sim_statistics_test.cpp mems_sim_imu_test.cpp sim_avar_test.cpp
  LIBS mems_sim_source_core)
