#pragma once
// Runs a validated graph: one thread per node, one ZeroMQ link per edge,
// end of stream propagated from sources to sinks, the first error stops
// everything and names its node.
#include <atomic>
#include <filesystem>
#include <functional>
#include <string>

#include "graph/graph_model.hpp"
#include "runtime/run_state.hpp"

namespace driftflow {

struct RunOptions {
  std::filesystem::path output_dir;               // sinks write their results here
  const std::atomic<int>* stop_signal = nullptr;  // non-zero: sources stop, graph drains
  std::function<void(const std::string&)> log;    // one line per call; default stderr
  int high_water_mark = 1000;                     // messages queued per link before send blocks
};

RunResult run_graph(const ResolvedGraph& graph, const RunOptions& options);

}  // namespace driftflow
