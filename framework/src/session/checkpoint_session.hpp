#pragma once
// A run's side of --checkpoint DIR [--resume] (docs/checkpoint.md): DIR
// locked for the run, its checkpoint read and matched to the request (the
// same graph, not finished, something committed), the plan the engine
// follows, and DIR told when the run has started and when it published.
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "engine/checkpoint_coordinator.hpp"
#include "graph/graph_model.hpp"
#include "session/graph_run.hpp"

namespace driftflow {

// Why the run cannot go ahead as asked, with what to do instead (exit 2).
struct CheckpointRefused : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class CheckpointSession {
 public:
  // Throws CheckpointRefused.
  CheckpointSession(const CheckpointRequest& request, const ResolvedGraph& graph,
                    const std::filesystem::path& out_dir);
  ~CheckpointSession();
  CheckpointSession(const CheckpointSession&) = delete;
  CheckpointSession& operator=(const CheckpointSession&) = delete;

  CheckpointPlan& plan() { return plan_; }
  bool resuming() const { return resumed_id_ != 0; }
  std::uint64_t resumed_id() const { return resumed_id_; }
  const std::string& resumed_run() const { return resumed_run_; }
  // The run to resume had published its results in OUT before it was
  // killed (only marking DIR finished was left): nothing runs again.
  bool already_published() const { return already_published_; }

  // A fresh start: DIR says run `run_id` is going with nothing committed,
  // so a --resume before its first checkpoint says so, and a fresh run may
  // replace it. Throws std::runtime_error when DIR cannot be written.
  void started(const std::string& run_id);
  // The run published its results: a --resume now has nothing to do.
  void published();

 private:
  CheckpointPlan plan_;
  std::uint64_t resumed_id_ = 0;
  std::string resumed_run_;
  bool already_published_ = false;
  int lock_fd_ = -1;
};

}  // namespace driftflow
