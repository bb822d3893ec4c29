# serial_source: live capture from a serial port (or a file / FIFO for replay).
driftflow_add_core(serial_source_core SOURCES
  checksum.cpp text_framer.cpp binary_framer.cpp gap_detector.cpp sample_assembler.cpp
  serial_device.cpp serial_capture.cpp capture_report.cpp source_config.cpp
  LIBS nlohmann_json::nlohmann_json)
# What checkpoints save of a capture (the one part that needs the plugin API).
driftflow_add_core(serial_source_checkpoint SOURCES capture_state.cpp
  LIBS serial_source_core driftflow::driftflow)
driftflow_add_plugin(serial_source SOURCES plugin.cpp plugin_params.cpp
  LIBS serial_source_checkpoint)
