#include "engine/checkpoint_coordinator.hpp"

#include <stdexcept>

namespace driftflow {

CheckpointCoordinator::CheckpointCoordinator(const CheckpointPlan& plan,
                                             std::vector<NodeIdentity> nodes, RunShared& shared)
    : plan_(plan), nodes_(std::move(nodes)), shared_(shared), done_(nodes_.size(), false) {
  if (plan_.resume_from) base_ = plan_.resume_from->id;
  committed_ = base_;
  plan_.resume_from.reset();  // its states are restored by then; no second copy
}

std::uint64_t CheckpointCoordinator::due(std::uint64_t last) const {
  const auto elapsed = std::chrono::steady_clock::now() - start_;
  const auto intervals = static_cast<std::uint64_t>(elapsed / plan_.interval);
  const std::uint64_t requested = base_ + intervals;
  const std::uint64_t next = std::max(last, base_) + 1;
  return next <= requested ? next : 0;
}

void CheckpointCoordinator::deliver(std::size_t node, std::uint64_t id,
                                    std::vector<std::byte> state) {
  std::lock_guard lock(mutex_);
  if (id <= committed_ || done_[node]) return;
  auto& states = pending_[id];
  if (states.empty()) states.resize(nodes_.size());
  states[node] = std::move(state);
  for (std::size_t k = 0; k < states.size(); ++k) {
    if (!states[k]) {
      if (done_[k]) pending_.erase(id);  // that node can no longer give it
      return;
    }
  }
  commit(id, states);
  pending_.erase(pending_.begin(), pending_.upper_bound(id));
}

void CheckpointCoordinator::commit(std::uint64_t id,
                                   std::vector<std::optional<std::vector<std::byte>>>& states) {
  checkpoint::Snapshot snapshot;
  snapshot.graph_sha256 = plan_.graph_sha256;
  snapshot.run_id = plan_.run_id;
  snapshot.id = id;
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    snapshot.nodes.push_back(
        {nodes_[k].name, nodes_[k].plugin, nodes_[k].version, std::move(*states[k])});
  }
  try {
    checkpoint::write_snapshot(plan_.dir, snapshot);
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
  for (auto it = pending_.begin(); it != pending_.end();) {
    it = it->second[node] ? std::next(it) : pending_.erase(it);
  }
}

std::uint64_t CheckpointCoordinator::committed() const {
  std::lock_guard lock(mutex_);
  return committed_;
}

}  // namespace driftflow
