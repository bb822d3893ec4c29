driftflow_add_core(ar_kalman_core SOURCES ar_model.cpp riccati.cpp kalman_filter.cpp
  white_state_filter.cpp model_reading.cpp
  LIBS Eigen3::Eigen)
driftflow_add_plugin(ar_kalman SOURCES plugin.cpp LIBS ar_kalman_core nlohmann_json::nlohmann_json)
