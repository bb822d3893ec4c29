# Whole-graph benchmarks (through the engine) and the message codec; the
# input maker for graphs/bench_chain.pbtxt.
add_executable(bench_make_f32 make_f32.cpp)
driftflow_warnings(bench_make_f32)

driftflow_add_bench(bench_codec SOURCES codec_bench.cpp LIBS driftflow::driftflow)
driftflow_add_bench(bench_finite_scan SOURCES finite_scan_bench.cpp LIBS driftflow::host)

# The graphs load these plugins at run time; build them first when present.
set(_graph_plugins file_source centering ar_kalman null_sink monitor mems_sim_source)
set(_missing "")
foreach(p IN LISTS _graph_plugins)
  if(NOT TARGET ${p})
    list(APPEND _missing ${p})
  endif()
endforeach()
if(_missing)
  message(STATUS "bench_graphs: not built, plugins missing from this build: ${_missing}")
else()
  driftflow_add_bench(bench_graphs SOURCES graph_bench.cpp LIBS driftflow::host)
  add_dependencies(bench_graphs ${_graph_plugins})
  target_compile_definitions(bench_graphs PRIVATE DRIFTFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
