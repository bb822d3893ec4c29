# allan_sink: overlapping Allan deviation of labelled streams and the IEEE
# 952/1293 noise terms fitted to it -> allan.json, allan.csv, allan.svg,
# allan_noise.csv and optionally Kalibr's imu.yaml. The core knows nothing of
# the framework but its header-only text and state helpers (driftflow/text.hpp,
# driftflow/state.hpp: the record as checkpoint state, sink_state.cpp).
driftflow_add_core(allan_sink_core
  SOURCES allan.cpp allan_ci.cpp allan_curve.cpp allan_summary.cpp allan_report.cpp
          noise_fit.cpp noise_units.cpp noise_report.cpp kalibr_yaml.cpp sink_state.cpp
  LIBS svg_plot Boost::headers Eigen3::Eigen nlohmann_json::nlohmann_json)
target_include_directories(allan_sink_core PRIVATE ${PROJECT_SOURCE_DIR}/framework/include)
driftflow_add_plugin(allan_sink SOURCES plugin.cpp LIBS allan_sink_core nlohmann_json::nlohmann_json)
