driftflow_add_bench(bench_network
  SOURCES tcp_loopback_bench.cpp live_latency_bench.cpp linked_graphs.cpp
  LIBS driftflow::host nlohmann_json::nlohmann_json)
add_dependencies(bench_network file_source null_sink mems_sim_source)
