// Whole graphs in one process, through the real engine (fused chains,
// pooled batches), at batch sizes 1, 64 and 4096:
//   BM_BenchChain   graphs/bench_chain.pbtxt as shipped (file_source f32 ->
//                   centering fixed -> ar_kalman steady AR(1) -> null_sink)
//   BM_SourceToSink file_source -> null_sink: the floor set by reading the
//                   file and moving messages, without the two kernels
//   BM_PassThroughStages the chain with 0 or 10 more centering stages
//   BM_GraphStartup the chain on a one-sample file: validation, plugin
//                   instances, threads and sockets, per run
//   BM_Monitor      the chain alone and with a monitor on every stream
//                   (--monitor), unpaced at batch 64 and 4096: what a live
//                   view costs the graph
//   BM_Paced10kHz   a simulated sensor paced at 10 kHz -> centering ->
//                   ar_kalman -> null_sink, alone and monitored: CPU per sample
//   BM_Checkpoint   the chain without checkpoints and with one every 10 ms
//                   (--checkpoint-every 10ms: markers, every node's state,
//                   one file written and synced each time), at batch 64
//                   and 4096: what checkpoints cost the graph
// One iteration runs a graph to the end; wall-clock time, since the work
// happens on the engine's threads. cpu_ns_per_sample adds the CPU time of
// all threads of the process: on a loaded machine wall time mostly measures
// how long the threads waited for a core, CPU time what the work cost. Each size reads enough
// samples to make start-up negligible (it is measured on its own by BM_GraphStartup).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench_signal.hpp"
#include "engine/engine.hpp"
#include "graph/attach_monitor.hpp"
#include "graph/graph_model.hpp"
#include "host/registry.hpp"

namespace {

namespace fs = std::filesystem;
using namespace driftflow;

// Temporary input files, removed when the process ends.
class Scratch {
 public:
  Scratch()
      : dir_(fs::temp_directory_path() / ("driftflow_bench_graphs_" + std::to_string(::getpid()))) {
    fs::create_directories(dir_);
  }
  ~Scratch() {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }
  const fs::path& dir() const { return dir_; }

  // A file of n float32 samples of the bench signal, made once per n.
  const fs::path& input(std::size_t n) {
    auto it = inputs_.find(n);
    if (it != inputs_.end()) return it->second;
    const fs::path file = dir_ / ("input_" + std::to_string(n) + ".f32");
    std::ofstream out(file, std::ios::binary);
    bench_signal::Generator gen(1);
    for (std::size_t i = 0; i < n; ++i) {
      const float v = static_cast<float>(gen.next());
      out.write(reinterpret_cast<const char*>(&v), sizeof v);
    }
    if (!out) throw std::runtime_error("cannot write " + file.string());
    return inputs_.emplace(n, file).first->second;
  }

 private:
  fs::path dir_;
  std::map<std::size_t, fs::path> inputs_;
};

Scratch& scratch() {
  static Scratch s;
  return s;
}

const Registry& registry() {
  static const Registry r;  // build-tree plugin folder, DRIFTFLOW_PLUGIN_PATH
  return r;
}

// Samples per run for a batch size: about the same wall time per run.
std::size_t samples_for(std::size_t batch) {
  if (batch <= 1) return 20000;
  if (batch <= 64) return std::size_t{1} << 20;
  return std::size_t{1} << 23;
}

ParsedGraph chain_file(const fs::path& input, std::size_t batch) {
  ParsedGraph g = parse_graph_file(std::string(DRIFTFLOW_SOURCE_DIR) + "/graphs/bench_chain.pbtxt");
  apply_override(g, "source.path=" + input.string());
  apply_override(g, "source.batch_size=" + std::to_string(batch));
  apply_override(g, "center.report_file=");
  apply_override(g, "kalman.report_file=");
  apply_override(g, "sink.quiet=true");
  return g;
}

ResolvedGraph chain(const fs::path& input, std::size_t batch) {
  return resolve_graph(chain_file(input, batch), registry());
}

// `parsed` as is (monitor false) or with a monitor on every stream, as
// `driftflow run --monitor 127.0.0.1:0` attaches it.
ResolvedGraph maybe_monitored(ParsedGraph parsed, bool monitor) {
  ResolvedGraph graph = resolve_graph(parsed, registry());
  if (!monitor) return graph;
  attach_monitor(parsed, graph, "127.0.0.1:0");
  return resolve_graph(parsed, registry());
}

ParsedGraph paced_10khz() {
  return parse_graph_text(R"(
name: "paced_10khz"
node { name: "source" plugin: "mems_sim_source" output_stream: "accel"
       param { key: "sample_rate_hz" value: "10000" } param { key: "samples" value: "20000" }
       param { key: "white_density" value: "0.005" } param { key: "ar_phi" value: "0.9" }
       param { key: "ar_sigma" value: "0.06" } param { key: "batch_size" value: "100" }
       param { key: "realtime" value: "true" } }
node { name: "center" plugin: "centering" input_stream: "accel" output_stream: "centered"
       param { key: "mode" value: "fixed" } param { key: "value" value: "0" }
       param { key: "report_file" value: "" } }
node { name: "kalman" plugin: "ar_kalman" input_stream: "in:centered" output_stream: "out:filtered"
       param { key: "phi" value: "0.9" } param { key: "q" value: "0.0036" }
       param { key: "r" value: "0.0025" } param { key: "report_file" value: "" } }
node { name: "sink" plugin: "null_sink" input_stream: "filtered" param { key: "quiet" value: "true" } }
)",
                          "paced_10khz.pbtxt");
}

// The chain with `stages` more pass-through nodes (centering fixed 0)
// between centering and the Kalman filter: what one more stage costs.
ResolvedGraph chain_with_stages(const fs::path& input, std::size_t stages) {
  std::string text = R"(
name: "chain_with_stages"
node { name: "source" plugin: "file_source" output_stream: "s0"
       param { key: "path" value: ")" +
                     input.string() + R"(" }
       param { key: "format" value: "f32" } param { key: "batch_size" value: "4096" } }
)";
  for (std::size_t i = 0; i <= stages; ++i) {
    const std::string value = i == 0 ? "3.0" : "0";
    text += "node { name: \"c" + std::to_string(i) + "\" plugin: \"centering\" input_stream: \"s" +
            std::to_string(i) + "\" output_stream: \"s" + std::to_string(i + 1) +
            "\" param { key: \"mode\" value: \"fixed\" } param { key: \"value\" value: \"" + value +
            "\" } param { key: \"report_file\" value: \"\" } }\n";
  }
  text += "node { name: \"kalman\" plugin: \"ar_kalman\" input_stream: \"in:s" +
          std::to_string(stages + 1) +
          "\" output_stream: \"out:filtered\" param { key: \"gain\" value: \"steady\" } "
          "param { key: \"phi\" value: \"0.95\" } param { key: \"q\" value: \"0.1\" } "
          "param { key: \"r\" value: \"1.0\" } param { key: \"report_file\" value: \"\" } }\n"
          "node { name: \"sink\" plugin: \"null_sink\" input_stream: \"filtered\" "
          "param { key: \"quiet\" value: \"true\" } }\n";
  return resolve_graph(parse_graph_text(text, "chain_with_stages.pbtxt"), registry());
}

ResolvedGraph source_to_sink(const fs::path& input, std::size_t batch) {
  const std::string text = R"(
name: "source_to_sink"
node { name: "source" plugin: "file_source" output_stream: "raw"
       param { key: "path" value: ")" +
                           input.string() +
                           R"(" }
       param { key: "format" value: "f32" }
       param { key: "batch_size" value: ")" +
                           std::to_string(batch) +
                           R"(" } }
node { name: "sink" plugin: "null_sink" input_stream: "raw" param { key: "quiet" value: "true" } }
)";
  return resolve_graph(parse_graph_text(text, "source_to_sink.pbtxt"), registry());
}

double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void run(benchmark::State& state, const ResolvedGraph& graph,
         CheckpointPlan* checkpoint = nullptr) {
  RunOptions options;
  options.output_dir = scratch().dir();
  options.checkpoint = checkpoint;
  std::string last_log;
  options.log = [&](const std::string& line) { last_log = line; };
  const RunResult result = run_graph(graph, options);
  if (result.exit_code != 0) state.SkipWithError((result.error + " " + last_log).c_str());
}

void per_sample(benchmark::State& state, std::size_t n, std::size_t batch, double cpu_s) {
  state.counters["batch"] = static_cast<double>(batch);
  state.counters["cpu_ns_per_sample"] =
      1e9 * cpu_s / (static_cast<double>(n) * static_cast<double>(state.iterations()));
  state.counters["ns_per_sample"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate |
                                                     benchmark::Counter::kInvert);
  state.counters["samples_per_s"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["ns_per_message"] = benchmark::Counter(
      static_cast<double>((n + batch - 1) / batch),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// Runs `make()` to the end once per iteration, wall and CPU time per sample.
template <class MakeGraph>
void time_graph(benchmark::State& state, std::size_t n, std::size_t batch, MakeGraph make,
                CheckpointPlan* checkpoint = nullptr) {
  try {
    const ResolvedGraph graph = make();
    double cpu_s = 0.0;
    for (auto _ : state) {
      const double t0 = process_cpu_seconds();
      run(state, graph, checkpoint);
      cpu_s += process_cpu_seconds() - t0;
    }
    per_sample(state, n, batch, cpu_s);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    for (auto _ : state) {
    }
  }
}

template <ResolvedGraph (*Make)(const fs::path&, std::size_t)>
void BM_Graph(benchmark::State& state) {
  const auto batch = static_cast<std::size_t>(state.range(0));
  const std::size_t n = samples_for(batch);
  time_graph(state, n, batch, [&] { return Make(scratch().input(n), batch); });
}

void BM_BenchChain(benchmark::State& state) { BM_Graph<chain>(state); }
void BM_SourceToSink(benchmark::State& state) { BM_Graph<source_to_sink>(state); }

// Extra pass-through stages (0 or 10) on the chain at batch 4096: the
// difference per stage is what docs/benchmarks.md reports.
void BM_PassThroughStages(benchmark::State& state) {
  const auto stages = static_cast<std::size_t>(state.range(0));
  const std::size_t n = samples_for(4096);
  time_graph(state, n, 4096, [&] { return chain_with_stages(scratch().input(n), stages); });
  state.counters["stages"] = static_cast<double>(stages);
}

void BM_GraphStartup(benchmark::State& state) {
  try {
    const ResolvedGraph graph = chain(scratch().input(1), 1);
    for (auto _ : state) run(state, graph);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    for (auto _ : state) {
    }
  }
}

void BM_Monitor(benchmark::State& state) {
  const auto batch = static_cast<std::size_t>(state.range(0));
  const bool monitor = state.range(1) != 0;
  // Long enough that the monitor's start and end (a server, two threads,
  // the last queued batches analysed) are a small part of a run.
  const std::size_t n = std::size_t{1} << 24;
  time_graph(state, n, batch,
             [&] { return maybe_monitored(chain_file(scratch().input(n), batch), monitor); });
  state.counters["monitor"] = monitor ? 1 : 0;
}

void BM_Paced10kHz(benchmark::State& state) {
  const bool monitor = state.range(0) != 0;
  time_graph(state, 20000, 100, [&] { return maybe_monitored(paced_10khz(), monitor); });
  state.counters["monitor"] = monitor ? 1 : 0;
}

void BM_Checkpoint(benchmark::State& state) {
  const auto batch = static_cast<std::size_t>(state.range(0));
  const bool on = state.range(1) != 0;
  const std::size_t n = std::size_t{1} << 23;
  CheckpointPlan plan;
  plan.dir = scratch().dir() / "checkpoint";
  plan.interval = std::chrono::milliseconds(10);
  plan.graph_sha256 = "bench";
  plan.run_id = "bench";
  time_graph(
      state, n, batch, [&] { return chain(scratch().input(n), batch); }, on ? &plan : nullptr);
  state.counters["checkpoint_every_ms"] = on ? 10 : 0;
}

BENCHMARK(BM_BenchChain)
    ->ArgName("batch")
    ->Arg(1)
    ->Arg(64)
    ->Arg(4096)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SourceToSink)
    ->ArgName("batch")
    ->Arg(1)
    ->Arg(64)
    ->Arg(4096)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PassThroughStages)
    ->ArgName("extra_stages")
    ->Arg(0)
    ->Arg(10)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GraphStartup)->UseRealTime()->Unit(benchmark::kMillisecond);
// Alone and monitored side by side, per batch size, so one run gives the ratio.
BENCHMARK(BM_Monitor)
    ->ArgNames({"batch", "monitor"})
    ->Args({64, 0})
    ->Args({64, 1})
    ->Args({4096, 0})
    ->Args({4096, 1})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
// Without and with checkpoints side by side, per batch size: one run gives the ratio.
BENCHMARK(BM_Checkpoint)
    ->ArgNames({"batch", "checkpoint"})
    ->Args({64, 0})
    ->Args({64, 1})
    ->Args({4096, 0})
    ->Args({4096, 1})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Paced10kHz)
    ->ArgName("monitor")
    ->Arg(0)
    ->Arg(1)
    ->Iterations(3)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
