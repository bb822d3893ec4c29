driftflow_add_plugin(array_sink SOURCES plugin.cpp)
