driftflow_add_plugin(array_source SOURCES plugin.cpp)
