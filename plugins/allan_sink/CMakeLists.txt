# allan_sink: overlapping Allan deviation of labelled streams -> allan.json,
# allan.csv, allan.svg. The core knows nothing of the framework.
driftflow_add_core(allan_sink_core
  SOURCES allan.cpp allan_ci.cpp allan_curve.cpp allan_summary.cpp allan_report.cpp
  LIBS svg_plot Boost::headers nlohmann_json::nlohmann_json)
driftflow_add_plugin(allan_sink SOURCES plugin.cpp LIBS allan_sink_core nlohmann_json::nlohmann_json)
