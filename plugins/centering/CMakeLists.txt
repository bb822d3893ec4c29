driftflow_add_core(centering_core SOURCES centering.cpp)
# The node's checkpoint state (checkpoint.hpp): a library of its own, so that
# tests/centering round-trips it through the framework's StateBuffer.
driftflow_add_core(centering_checkpoint SOURCES checkpoint.cpp
  LIBS centering_core driftflow::driftflow)
driftflow_add_plugin(centering SOURCES plugin.cpp
  LIBS centering_checkpoint nlohmann_json::nlohmann_json)
