find_package(benchmark REQUIRED)

# driftflow_add_bench(NAME SOURCES src... [LIBS libs...])
function(driftflow_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE benchmark::benchmark ${ARG_LIBS})
  driftflow_warnings(${name})
  set_property(GLOBAL APPEND PROPERTY DRIFTFLOW_BENCHES ${name})
  # Benchmarks are not tests: ctest only proves each one runs (one short
  # repetition, no timing asserted). `make bench` measures.
  add_test(NAME BenchRuns.${name} COMMAND ${name} --benchmark_min_time=0.0001
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(BenchRuns.${name} PROPERTIES TIMEOUT 600 LABELS bench)
endfunction()

driftflow_add_subdirs("${CMAKE_CURRENT_SOURCE_DIR}")
