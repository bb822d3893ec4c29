# libFuzzer targets (clang only). Built in a build folder of their own,
# configured by scripts/fuzz.sh with CC=clang CXX=clang++ -DDRIFTFLOW_FUZZ=ON
# and CMAKE_CXX_FLAGS carrying -fsanitize=address,undefined,fuzzer-no-link so
# the libraries a target links (libdriftflow, the protobuf code, the plugin
# cores) are instrumented too; each target adds the libFuzzer main.
# The top-level CMakeLists always adds this folder; it is empty unless asked.
if(NOT DRIFTFLOW_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DRIFTFLOW_FUZZ needs clang (CC=clang CXX=clang++); see scripts/fuzz.sh")
endif()
if(NOT CMAKE_CXX_FLAGS MATCHES "fuzzer-no-link")
  message(WARNING "DRIFTFLOW_FUZZ without -fsanitize=fuzzer-no-link in CMAKE_CXX_FLAGS: "
                  "the libraries are not coverage-instrumented (use scripts/fuzz.sh)")
endif()

set(fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
               -fno-omit-frame-pointer)
# driftflow_add_fuzzer(NAME SOURCES src... LIBS libs...)
function(driftflow_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/fuzz")
  target_compile_options(${name} PRIVATE ${fuzz_flags})
  target_link_options(${name} PRIVATE ${fuzz_flags})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  driftflow_warnings(${name})
endfunction()

# Graph files: text-format parser, --set overrides, whole-graph validation
# against the plugins of this build tree.
driftflow_add_fuzzer(fuzz_graph SOURCES fuzz_graph.cpp LIBS driftflow::host)
# What arrives from the network: the WireHeader frame, and the Envelope
# payload as the receiver renumbers it and the node runner decodes it.
driftflow_add_fuzzer(fuzz_wire_header SOURCES fuzz_wire_header.cpp LIBS driftflow::host)
driftflow_add_fuzzer(fuzz_envelope SOURCES fuzz_envelope.cpp LIBS driftflow::host)

if(TARGET file_source_core)
  driftflow_add_fuzzer(fuzz_csv SOURCES fuzz_csv.cpp LIBS file_source_core)
endif()
# The serial text and binary framers: the driver (with its invariants) is
# the one serial_source's own seeded test runs, compiled here with libFuzzer.
if(TARGET serial_source_core)
  driftflow_add_fuzzer(fuzz_serial
    SOURCES ${CMAKE_SOURCE_DIR}/tests/serial_source/fuzz_parsers.cpp LIBS serial_source_core)
  target_compile_definitions(fuzz_serial PRIVATE SERIAL_LIBFUZZER)
  target_include_directories(fuzz_serial PRIVATE ${CMAKE_SOURCE_DIR}/tests/serial_source)
endif()
# Every plugin of the build tree on parameter sets drawn from the input
# (scripts/fuzz.sh builds the plugins it runs for this target).
driftflow_add_fuzzer(fuzz_plugin_params SOURCES fuzz_plugin_params.cpp LIBS driftflow::host)
target_include_directories(fuzz_plugin_params PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)

# The monitor's web server: a request as its sessions parse it (Beast),
# then our routing and token check.
if(TARGET monitor_core)
  driftflow_add_fuzzer(fuzz_monitor_request SOURCES fuzz_monitor_request.cpp LIBS monitor_core)
endif()
