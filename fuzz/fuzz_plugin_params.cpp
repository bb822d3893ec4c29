// Fuzz target: every plugin of this build tree with parameter sets drawn
// from the input, each value inside its declared range (docs/reliability.md,
// class "in-range parameters"). The graph (a short simulated stream into the
// plugin, its outputs into null sinks) must be refused at validation or run
// to an end, a node error or a stop; a crash, a hang, a sanitizer report or
// an exception escaping the engine is a bug. The seeded property test
// (tests/reliability/param_property_test.cpp) runs the same graphs through
// the CLI.
//
// Input: byte 0 picks the plugin; then, per parameter in declaration order,
// one byte chooses default / lower end / upper end / a point between, and
// the next 8 bytes place that point (or pick a choice).
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

#include "driftflow/text.hpp"
#include "engine/engine.hpp"
#include "graph/graph_model.hpp"
#include "host/registry.hpp"
#include "plugin_harness.hpp"

namespace {

using namespace driftflow;

const Registry& registry() {
  static const Registry instance;
  return instance;
}

class FuzzInput {
 public:
  FuzzInput(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint8_t byte() { return at_ < size_ ? data_[at_++] : 0; }
  double unit() {  // in [0, 1]
    std::uint64_t bits = 0;
    for (int i = 0; i < 8; ++i) bits = bits << 8 | byte();
    return static_cast<double>(bits >> 11) / static_cast<double>(std::uint64_t{1} << 53);
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t at_ = 0;
};

const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() /
             ("driftflow-fuzz-params-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::string record;
    for (int i = 0; i < 500; ++i) record += shortest_text(0.01 * std::sin(0.1 * i) - 9.8) + "\n";
    std::FILE* f = std::fopen((d / "record.csv").c_str(), "w");
    std::fputs(record.c_str(), f);
    std::fclose(f);
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (registry().find("mems_sim_source") == nullptr || registry().find("null_sink") == nullptr) {
    std::abort();  // the feeding source and the sinks are part of every graph
  }
  scratch();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzInput in(data, size);
  const auto plugins = registry().all();
  const PluginInfo& info = plugins[in.byte() % plugins.size()]->info();
  const std::string text = testing::graph_around(
      info, (scratch() / "record.csv").string(), 300, [&](const ParamSpec& spec) {
        const int pick = in.byte() % 4;
        return testing::value_in_range(spec, pick, in.unit());
      });
  ResolvedGraph graph;
  try {
    graph = resolve_graph(parse_graph_text(text, "fuzz.pbtxt"), registry());
  } catch (const GraphError&) {
    return 0;  // a refusal at validation
  }
  // A run that is still going after 200 ms (a long simulated record, a
  // paced source) is asked to stop; it must then end.
  std::atomic<int> stop{0};
  std::atomic<bool> done{false};
  std::thread watchdog([&] {
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(200);
    while (!done.load() && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    stop.store(2);
  });
  RunOptions options;
  options.output_dir = scratch() / "out";
  options.stop_signal = &stop;
  options.log = [](const std::string&) {};
  const RunResult result = run_graph(graph, options);
  done.store(true);
  watchdog.join();
  if (result.exit_code == 1 && result.error.find("node '") == std::string::npos) std::abort();
  return 0;
}
