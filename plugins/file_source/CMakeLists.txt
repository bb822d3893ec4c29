driftflow_add_core(file_source_core SOURCES csv_reader.cpp binary_reader.cpp file_identity.cpp)
driftflow_add_plugin(file_source SOURCES plugin.cpp LIBS file_source_core)
