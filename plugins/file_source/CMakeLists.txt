driftflow_add_core(file_source_core SOURCES csv_reader.cpp binary_reader.cpp file_identity.cpp)
# driftflow/text.hpp (header-only) for the fields shown in messages.
target_include_directories(file_source_core PRIVATE ${PROJECT_SOURCE_DIR}/framework/include)
driftflow_add_plugin(file_source SOURCES plugin.cpp LIBS file_source_core)
