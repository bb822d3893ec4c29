#include "engine/checkpoint_coordinator.hpp"

#include <stdexcept>

namespace driftflow {

CheckpointCoordinator::CheckpointCoordinator(const CheckpointPlan& plan,
                                             std::vector<NodeIdentity> nodes, RunShared& shared)
    : dir_(plan.dir),
      interval_(plan.interval),
      graph_sha256_(plan.graph_sha256),
      run_id_(plan.run_id),
      nodes_(std::move(nodes)),
      shared_(shared),
      done_(nodes_.size(), false) {
  if (plan.resume_from) base_ = plan.resume_from->id;
  committed_ = base_;
  triggered_ = base_;
}

std::uint64_t CheckpointCoordinator::due(std::uint64_t last) {
  std::lock_guard lock(mutex_);
  if (any_done_) return 0;
  const auto now = std::chrono::steady_clock::now();
  if (triggered_ == committed_ && now - triggered_at_ >= interval_) {
    ++triggered_;
    triggered_at_ = now;
  }
  return last < triggered_ ? triggered_ : 0;
}

void CheckpointCoordinator::deliver(std::size_t node, std::uint64_t id,
                                    std::vector<std::byte> state) {
  std::vector<std::optional<std::vector<std::byte>>> complete;
  {
    std::lock_guard lock(mutex_);
    if (id <= committed_ || any_done_) return;
    auto& states = pending_[id];
    if (states.empty()) states.resize(nodes_.size());
    states[node] = std::move(state);
    for (const auto& s : states) {
      if (!s) return;
    }
    complete = std::move(states);
    pending_.erase(pending_.begin(), pending_.upper_bound(id));
  }
  // Written outside the lock: the sources asking whether a marker is due
  // do not wait for the fsyncs (none is triggered before this one is in).
  commit(id, std::move(complete));
}

void CheckpointCoordinator::commit(std::uint64_t id,
                                   std::vector<std::optional<std::vector<std::byte>>> states) {
  checkpoint::Snapshot snapshot;
  snapshot.graph_sha256 = graph_sha256_;
  snapshot.run_id = run_id_;
  snapshot.id = id;
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    snapshot.nodes.push_back(
        {nodes_[k].name, nodes_[k].plugin, nodes_[k].version, std::move(*states[k])});
  }
  try {
    checkpoint::write_snapshot(dir_, snapshot);
    std::lock_guard lock(mutex_);
    committed_ = id;
  } catch (const std::exception& e) {
    // A checkpoint the user asked for and cannot have: stop, rather than
    // run on with nothing to resume from.
    shared_.fail("(checkpoint)", e.what());
  }
}

void CheckpointCoordinator::node_done(std::size_t node) {
  std::lock_guard lock(mutex_);
  done_[node] = true;
  any_done_ = true;
  pending_.clear();
}

std::uint64_t CheckpointCoordinator::committed() const {
  std::lock_guard lock(mutex_);
  return committed_;
}

}  // namespace driftflow
