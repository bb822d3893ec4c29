#pragma once
// Runs a validated graph: chains of single-input nodes on the thread of
// their source, a thread per source and per node that reads several
// streams, batches handed over by reference, end of stream propagated from
// sources to sinks; the first error stops everything and names its node.
#include <atomic>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>

#include "engine/checkpoint_coordinator.hpp"
#include "graph/graph_model.hpp"
#include "runtime/run_state.hpp"

namespace driftflow {

struct RunOptions {
  std::filesystem::path output_dir;               // sinks write their results here
  const std::atomic<int>* stop_signal = nullptr;  // non-zero: sources stop, graph drains
  std::function<void(const std::string&)> log;    // one line per call; default stderr
  // Messages queued on each side of the ZeroMQ link between a graph thread
  // and a network stream's thread. Small: the network thread's own window
  // (bytes in flight) is the bound that matters, and at 1000 a fast
  // producer queued 2000 batches here (128 MiB of 4096-sample batches, all
  // fresh memory) ahead of it.
  int high_water_mark = 32;
  // Bytes of samples queued per input of a node that has a thread of its
  // own, before its producer waits: a few batches, so they are still in
  // cache when read.
  std::size_t queue_bytes = 256 * 1024;
  // Aligned checkpoints into plan->dir, and a resumption from one
  // (docs/checkpoint.md); null: none. Its resume_from is released once the
  // nodes are restored (it holds every node's state).
  CheckpointPlan* checkpoint = nullptr;
};

RunResult run_graph(const ResolvedGraph& graph, const RunOptions& options);

}  // namespace driftflow
