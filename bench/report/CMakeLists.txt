# The budget report: bench_kernel_driver (fixed workloads for instruction
# counts) and bench_budget (targets.pbtxt + benchmark JSON + counts ->
# bench/results/budget.md). scripts/bench.sh drives both.
find_path(VALGRIND_INCLUDE_DIR valgrind/callgrind.h)

# The kernels come from other plugins' cores; the driver is built only when
# all of them are part of this build (DRIFTFLOW_ONLY may leave some out).
set(_kernel_cores centering_core ar_kalman_core serial_source_core serial_emulator_lib
  allan_sink_core model_identifier_core pendulum_subtractor_core)
set(_missing "")
foreach(t IN LISTS _kernel_cores)
  if(NOT TARGET ${t})
    list(APPEND _missing ${t})
  endif()
endforeach()
if(NOT VALGRIND_INCLUDE_DIR)
  message(STATUS "bench_kernel_driver: not built, valgrind/callgrind.h not found (apt-get install valgrind)")
elseif(_missing)
  message(STATUS "bench_kernel_driver: not built, missing from this build: ${_missing}")
else()
  add_executable(bench_kernel_driver kernel_driver.cpp instruction_counter.cpp
    kernels_streaming.cpp kernels_record.cpp)
  target_include_directories(bench_kernel_driver PRIVATE ${VALGRIND_INCLUDE_DIR}
    ${CMAKE_CURRENT_SOURCE_DIR}/../graphs)
  target_link_libraries(bench_kernel_driver PRIVATE ${_kernel_cores})
  driftflow_warnings(bench_kernel_driver)
endif()

# bench_budget reads targets.pbtxt through its own small schema
# (bench/targets.proto), generated here and not in framework/proto.
set(_targets_proto ${CMAKE_CURRENT_SOURCE_DIR}/../targets.proto)
set(_gen ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${_gen})
add_custom_command(
  OUTPUT ${_gen}/targets.pb.cc ${_gen}/targets.pb.h
  COMMAND protobuf::protoc --cpp_out=${_gen} -I ${CMAKE_CURRENT_SOURCE_DIR}/.. ${_targets_proto}
  DEPENDS ${_targets_proto} protobuf::protoc
  COMMENT "protoc targets.proto")
add_executable(bench_budget budget.cpp ${_gen}/targets.pb.cc)
target_include_directories(bench_budget PRIVATE ${_gen})
target_link_libraries(bench_budget PRIVATE protobuf::libprotobuf nlohmann_json::nlohmann_json)
# Warnings as errors on our source, not on protoc's output.
set_source_files_properties(budget.cpp PROPERTIES COMPILE_OPTIONS "${DRIFTFLOW_WARNING_FLAGS}")

# After every bench folder has registered (bench/report is not the last one
# alphabetically): the list of suites for scripts/bench.sh, and one target
# that builds everything the report needs.
function(driftflow_bench_report_targets)
  get_property(benches GLOBAL PROPERTY DRIFTFLOW_BENCHES)
  set(lines "")
  foreach(b IN LISTS benches)
    string(APPEND lines "$<TARGET_FILE:${b}>\n")
  endforeach()
  file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/bench/benches.txt CONTENT "${lines}")
  set(deps ${benches} bench_budget)
  foreach(t bench_kernel_driver bench_make_f32 driftflow_cli)
    if(TARGET ${t})
      list(APPEND deps ${t})
    endif()
  endforeach()
  add_custom_target(driftflow_benches)
  add_dependencies(driftflow_benches ${deps})
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL driftflow_bench_report_targets)
