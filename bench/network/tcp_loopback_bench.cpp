// Whole-graph cost of a network stream over TCP loopback: a capture graph
// (file_source -> network stream) and a processing graph (network stream
// -> null_sink) run in one process on two engines, as two hosts would.
// Reports ns per sample and samples/s for batch sizes 1, 64, 4096; the
// time includes handshake, acknowledgements and end of stream.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>

#include "linked_graphs.hpp"

namespace {

std::filesystem::path input_file(std::size_t samples) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("driftflow_bench_net_" + std::to_string(samples) + ".f64");
  if (!std::filesystem::exists(path)) {
    std::ofstream out(path, std::ios::binary);
    for (std::size_t i = 0; i < samples; ++i) {
      const double v = static_cast<double>(i) * 1e-3;
      out.write(reinterpret_cast<const char*>(&v), sizeof v);
    }
  }
  return path;
}

void BM_TcpLoopbackGraph(benchmark::State& state) {
  const auto batch = static_cast<std::size_t>(state.range(0));
  const std::size_t samples = batch == 1 ? 20000 : 1000000;
  const auto input = input_file(samples);
  const auto out = std::filesystem::temp_directory_path() / "driftflow_bench_net_out";
  for (auto _ : state) {
    const std::string capture =
        "name: \"capture\"\nnode { name: \"source\" plugin: \"file_source\" output_stream: "
        "\"raw\"\n param { key: \"path\" value: \"" +
        input.string() +
        "\" }\n param { key: \"format\" value: \"f64\" }\n"
        " param { key: \"sample_rate_hz\" value: \"1000\" }\n"
        " param { key: \"batch_size\" value: \"" +
        std::to_string(batch) +
        "\" } }\n"
        "network { stream: \"raw\" endpoint: \"tcp://127.0.0.1:*\" insecure: true "
        "replay_seconds: 100000 }\n";
    const std::string process =
        "name: \"process\"\nnode { name: \"sink\" plugin: \"null_sink\" input_stream: \"raw\" "
        "}\nnetwork { stream: \"raw\" endpoint: \"ENDPOINT\" insecure: true }\n";
    const auto run = benchnet::run_linked(capture, out / "capture", process, out / "process");
    if (!run.ok()) {
      state.SkipWithError(run.error().c_str());
      break;
    }
  }
  state.counters["samples_per_s"] = benchmark::Counter(
      static_cast<double>(samples), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["ns_per_sample"] = benchmark::Counter(
      static_cast<double>(samples) * 1e-9,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_TcpLoopbackGraph)
    ->Arg(1)
    ->Arg(64)
    ->Arg(4096)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

}  // namespace
