driftflow_add_core(ar_kalman_core SOURCES ar_model.cpp riccati.cpp kalman_filter.cpp
  white_state_filter.cpp model_reading.cpp
  LIBS Eigen3::Eigen)
# The node's checkpoint state (filter_state.hpp): a library of its own, so
# that tests/ar_kalman round-trips it through the framework's StateBuffer.
driftflow_add_core(ar_kalman_checkpoint SOURCES filter_state.cpp
  LIBS ar_kalman_core driftflow::driftflow)
driftflow_add_plugin(ar_kalman SOURCES plugin.cpp kalman_report.cpp
  LIBS ar_kalman_checkpoint nlohmann_json::nlohmann_json)
