driftflow_add_test(test_serial_source
  SOURCES checksum_test.cpp text_framer_test.cpp binary_framer_test.cpp gap_detector_test.cpp
          sample_assembler_test.cpp pty_capture_test.cpp device_test.cpp emulator_test.cpp
          cli_e2e_test.cpp fuzz_parsers.cpp fuzz_smoke_test.cpp plugin_help_test.cpp
  LIBS serial_source_core serial_emulator_lib Threads::Threads nlohmann_json::nlohmann_json)
# The end-to-end tests run the CLI with these plugins.
add_dependencies(test_serial_source serial_source csv_sink driftflow_cli)

# libFuzzer target (clang only):
#   CXX=clang++ cmake ... && ninja fuzz_serial_parsers && ./fuzz_serial_parsers -max_total_time=60
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(fuzz_serial_parsers fuzz_parsers.cpp)
  target_compile_definitions(fuzz_serial_parsers PRIVATE SERIAL_LIBFUZZER)
  target_compile_options(fuzz_serial_parsers PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_serial_parsers PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_serial_parsers PRIVATE serial_source_core)
endif()
