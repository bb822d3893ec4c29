driftflow_add_core(null_sink_core SOURCES latency_recorder.cpp)
driftflow_add_plugin(null_sink SOURCES plugin.cpp LIBS null_sink_core nlohmann_json::nlohmann_json)
