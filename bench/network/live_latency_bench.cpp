// Source-to-sink latency of a live stream at 100 Hz, one sample per batch:
// mems_sim_source (realtime: each batch leaves when its sample is due,
// stamped on the monotonic clock) -> null_sink (latency: arrival minus
// that stamp). In one graph, and split over TCP loopback (capture graph
// connecting, processing graph bound, as a capture host streams to a
// processing host). The first 0.5 s (start-up, TCP handshake) is not
// measured. Counters: p50/p99/max in microseconds over 1000 samples (10 s
// of wall time per run); the iteration time is that wall time.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/engine.hpp"
#include "graph/graph_model.hpp"
#include "host/registry.hpp"
#include "linked_graphs.hpp"

namespace {

using namespace driftflow;

constexpr int kSamples = 1000;  // at 100 Hz: 10 s

std::string source_node() {
  return "node { name: \"source\" plugin: \"mems_sim_source\" output_stream: \"raw\"\n"
         " param { key: \"samples\" value: \"" +
         std::to_string(kSamples) +
         "\" } param { key: \"sample_rate_hz\" value: \"100\" }\n"
         " param { key: \"batch_size\" value: \"1\" } param { key: \"realtime\" value: \"true\" }\n"
         " param { key: \"white_density\" value: \"0.002\" } }\n";
}

std::string sink_node() {
  return "node { name: \"sink\" plugin: \"null_sink\" input_stream: \"raw\"\n"
         " param { key: \"latency\" value: \"true\" } param { key: \"latency_warmup_s\" "
         "value: \"0.5\" } param { key: \"quiet\" value: \"true\" } }\n";
}

// Counters from <out>/sink_latency.json; false when it is missing.
bool report(benchmark::State& state, const std::filesystem::path& out) {
  std::ifstream in(out / "sink_latency.json");
  const auto json = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (json.is_discarded()) return false;
  state.counters["p50_us"] = json["p50_us"].get<double>();
  state.counters["p99_us"] = json["p99_us"].get<double>();
  state.counters["max_us"] = json["max_us"].get<double>();
  state.counters["batches"] = json["batches"].get<double>();
  return true;
}

void BM_LiveLatencyInProcess(benchmark::State& state) {
  static Registry registry;
  const auto out = std::filesystem::temp_directory_path() / "driftflow_bench_latency_local";
  const auto graph = resolve_graph(
      parse_graph_text("name: \"live\"\n" + source_node() + sink_node(), "live"), registry);
  for (auto _ : state) {
    std::filesystem::remove_all(out);
    RunOptions options;
    options.output_dir = out;
    options.log = [](const std::string&) {};
    const RunResult result = run_graph(graph, options);
    if (result.exit_code != 0) {
      state.SkipWithError(result.error.c_str());
      return;
    }
  }
  if (!report(state, out)) state.SkipWithError("no sink_latency.json");
}
BENCHMARK(BM_LiveLatencyInProcess)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

void BM_LiveLatencyTcpLoopback(benchmark::State& state) {
  const auto out = std::filesystem::temp_directory_path() / "driftflow_bench_latency_tcp";
  const std::string process = "name: \"process\"\n" + sink_node() +
                              "network { stream: \"raw\" endpoint: \"tcp://127.0.0.1:*\" "
                              "mode: BIND insecure: true }\n";
  const std::string capture = "name: \"capture\"\n" + source_node() +
                              "network { stream: \"raw\" endpoint: \"ENDPOINT\" mode: CONNECT "
                              "insecure: true }\n";
  for (auto _ : state) {
    std::filesystem::remove_all(out);
    const auto run = benchnet::run_linked(process, out / "process", capture, out / "capture");
    if (!run.ok()) {
      state.SkipWithError(run.error().c_str());
      return;
    }
  }
  if (!report(state, out / "process")) state.SkipWithError("no sink_latency.json");
}
BENCHMARK(BM_LiveLatencyTcpLoopback)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace
BENCHMARK_MAIN();
