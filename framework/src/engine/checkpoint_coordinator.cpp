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

// After a node finished, nothing new is triggered, but the checkpoint in
// flight still goes to every source that has not injected it: the node may
// have saved its state for it (a network stream's last marker, just before
// its end), and without the other sources' markers it would wait for ever.
std::uint64_t CheckpointCoordinator::due(std::uint64_t last) {
  std::lock_guard lock(mutex_);
  if (any_done_) return last < triggered_ && triggered_ > committed_ ? triggered_ : 0;
  const auto now = std::chrono::steady_clock::now();
  if (triggered_ == committed_ && now - triggered_at_ >= interval_) {
    ++triggered_;
    triggered_at_ = now;
  }
  return last < triggered_ ? triggered_ : 0;
}

std::uint64_t CheckpointCoordinator::due_now(std::uint64_t last) {
  std::lock_guard lock(mutex_);
  if (any_done_) return last < triggered_ && triggered_ > committed_ ? triggered_ : 0;
  if (triggered_ == committed_) {
    ++triggered_;
    triggered_at_ = std::chrono::steady_clock::now();
  }
  return last < triggered_ ? triggered_ : 0;
}

void CheckpointCoordinator::deliver(std::size_t node, std::uint64_t id,
                                    std::vector<std::byte> state) {
  std::vector<std::optional<std::vector<std::byte>>> complete;
  {
    std::lock_guard lock(mutex_);
    if (id <= committed_) return;
    auto& states = pending_[id];
    if (states.empty()) states.resize(nodes_.size());
    states[node] = std::move(state);
    for (std::size_t k = 0; k < states.size(); ++k) {
      if (states[k]) continue;
      // A node that finished before this marker reached it never will.
      if (done_[k]) pending_.erase(id);
      return;
    }
    complete = std::move(states);
    pending_.erase(pending_.begin(), pending_.upper_bound(id));
    committing_ = true;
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
    committing_ = false;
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
  // The markers of a stream come before its end, so a checkpoint this node
  // took before finishing may still be completed by the others (the one a
  // network stream asks for just before its end: due_now()).
  std::erase_if(pending_, [&](const auto& entry) { return !entry.second[node]; });
}

bool CheckpointCoordinator::closed() const {
  std::lock_guard lock(mutex_);
  return any_done_ && pending_.empty() && !committing_;
}

std::uint64_t CheckpointCoordinator::committed() const {
  std::lock_guard lock(mutex_);
  return committed_;
}

}  // namespace driftflow
