#pragma once
// A validated graph run as a whole, as `driftflow run` and the Python module
// run it: the output folder made and tried first, the run into a staging
// folder, its provenance, and the results published (results/run_folder)
// when it ends, also when stopped by a signal or failed.
#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "graph/graph_model.hpp"
#include "runtime/run_state.hpp"

namespace driftflow {

// --checkpoint DIR [--checkpoint-every T] [--resume] (docs/checkpoint.md).
struct CheckpointRequest {
  std::filesystem::path dir;
  std::chrono::nanoseconds every{std::chrono::seconds(10)};
  bool resume = false;
};

struct GraphRunOptions {
  std::filesystem::path out_dir;
  std::vector<std::string> overrides;             // as given, for run.json
  const std::atomic<int>* stop_signal = nullptr;  // non-zero: sources stop, graph drains
  std::function<void(const std::string&)> log;    // one line per call; default stderr
  std::optional<CheckpointRequest> checkpoint;
};

struct GraphRunOutcome {
  // 0, 1 (the graph failed, or publishing did), 2 (the output folder is
  // unusable: nothing ran), 128 + signal (stopped, results published).
  int exit_code = 0;
  RunResult run;  // the graph's own result: its error names the node
  // "output folder DIR: ...": unusable before the run (exit 2, another
  // folder would do), or publishing failed after it (exit 1).
  std::string folder_error;
  bool output_folder_problem = false;
  // Why the run was refused before anything ran (exit 2): a checkpoint
  // that does not fit (another graph's, finished, damaged, missing).
  std::string refused;
  // Stopped by a signal before the end of its input, with a checkpoint: not
  // published, its staging folder kept for --resume.
  bool kept_for_resume = false;
};

GraphRunOutcome run_and_publish(const ResolvedGraph& graph, const GraphRunOptions& options);

// The wired graph as Graphviz text (pipe into `dot -Tsvg`).
std::string graph_dot(const ResolvedGraph& graph);

}  // namespace driftflow
