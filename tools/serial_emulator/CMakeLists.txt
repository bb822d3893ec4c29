# The sensor emulator: a library the serial_source tests drive directly, and
# the driftflow-serial-emulator executable. It frames samples with
# serial_source's encoders, so it is built only where that plugin is.
if(NOT TARGET serial_source_core)
  return()
endif()
add_library(serial_emulator_lib STATIC
  pty_pair.cpp frame_encoder.cpp uart_misclock.cpp sample_generator.cpp)
target_include_directories(serial_emulator_lib PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(serial_emulator_lib PUBLIC serial_source_core)
if(TARGET mems_sim_source_core)
  target_link_libraries(serial_emulator_lib PRIVATE mems_sim_source_core)
  target_compile_definitions(serial_emulator_lib PRIVATE SERIAL_EMULATOR_HAVE_MEMS_SIM)
endif()
driftflow_warnings(serial_emulator_lib)
add_executable(driftflow_serial_emulator main.cpp)
set_target_properties(driftflow_serial_emulator PROPERTIES
  OUTPUT_NAME driftflow-serial-emulator RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
target_link_libraries(driftflow_serial_emulator PRIVATE serial_emulator_lib)
driftflow_warnings(driftflow_serial_emulator)
install(TARGETS driftflow_serial_emulator RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
