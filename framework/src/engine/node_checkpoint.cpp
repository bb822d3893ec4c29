// NodeRunner's part in aligned checkpoints (docs/checkpoint.md): a source
// injects a marker between two produce() calls when one is due; a node
// takes its checkpoint when the marker has arrived on every open input
// (holding, meanwhile, each input that already delivered it, so nothing
// after the marker is read early), then passes the marker to every
// consumer. A node's saved state is the engine's own counters for it
// (sequence numbers and stream constants, so the resumed run's streams
// continue where they were), then the node's bytes.
#include <stdexcept>

#include "driftflow/state_buffer.hpp"
#include "engine/node_runner.hpp"

namespace driftflow {

void NodeRunner::take_part_in_checkpoints(CheckpointCoordinator& coordinator, std::size_t index) {
  checkpoints_ = &coordinator;
  checkpoint_index_ = index;
  checkpoint_last_ = coordinator.first_id();
}

void NodeRunner::inject_due_checkpoint() {
  if (checkpoints_ == nullptr) return;
  if (const std::uint64_t id = checkpoints_->due(checkpoint_last_); id != 0) take_checkpoint(id);
}

void NodeRunner::deliver_checkpoint(PortIndex port, std::uint64_t id) {
  InputState& in = input(port, "checkpoint marker");
  if (checkpoints_ == nullptr) return;
  if (id <= checkpoint_last_ || (checkpoint_aligning_ != 0 && id != checkpoint_aligning_)) {
    throw NodeFailure{name_, where(in) + ": checkpoint marker " + std::to_string(id) +
                                 " out of order (taken " + std::to_string(checkpoint_last_) +
                                 ", aligning " + std::to_string(checkpoint_aligning_) + ")"};
  }
  in.checkpoint_seen = id;
  checkpoint_aligning_ = id;
  if (queues_) queues_->hold(port);
  take_checkpoint_when_aligned();
}

void NodeRunner::take_checkpoint_when_aligned() {
  for (const auto& in : inputs_) {
    if (in.connected && !in.ended && in.checkpoint_seen != checkpoint_aligning_) return;
  }
  const std::uint64_t id = checkpoint_aligning_;
  checkpoint_aligning_ = 0;
  take_checkpoint(id);
  if (queues_) queues_->release_all();
}

void NodeRunner::take_checkpoint(std::uint64_t id) {
  checkpoint_last_ = id;
  StateBuffer state;
  state.value<std::uint64_t>(outputs_.size());
  for (const auto& out : outputs_) {
    state.value(out.sequence);
    state.value(out.samples);
  }
  state.value<std::uint64_t>(inputs_.size());
  for (const auto& in : inputs_) {
    state.value(in.expected_sequence);
    state.value<std::uint8_t>(in.shaped ? 1 : 0);
    state.value(in.channels);
    state.value(in.sample_rate_hz);
    state.text(in.unit);
  }
  guarded([&] { instance_.node->save(state, *this); });
  checkpoints_->deliver(checkpoint_index_, id, state.take());
  for (auto& out : outputs_) {
    for (auto& link : out.links) link->push_checkpoint(id);
  }
}

void NodeRunner::finished_for_checkpoints() {
  if (checkpoints_ != nullptr) checkpoints_->node_done(checkpoint_index_);
}

void NodeRunner::restore_state(std::span<const std::byte> bytes) {
  StateBytesReader state(bytes);
  if (state.value<std::uint64_t>() != outputs_.size()) {
    throw std::runtime_error("the checkpoint has another number of outputs for this node");
  }
  for (auto& out : outputs_) {
    out.sequence = state.value<std::uint64_t>();
    out.samples = state.value<std::uint64_t>();
  }
  if (state.value<std::uint64_t>() != inputs_.size()) {
    throw std::runtime_error("the checkpoint has another number of inputs for this node");
  }
  for (auto& in : inputs_) {
    in.expected_sequence = state.value<std::uint64_t>();
    in.shaped = state.value<std::uint8_t>() != 0;
    in.channels = state.value<std::uint32_t>();
    in.sample_rate_hz = state.value<double>();
    in.unit = state.text();
  }
  instance_.node->restore(state, *this);
  if (state.remaining() != 0) {
    throw std::runtime_error("the node read " + std::to_string(bytes.size() - state.remaining()) +
                             " of its " + std::to_string(bytes.size()) +
                             " saved bytes (a plugin whose save and restore disagree)");
  }
}

}  // namespace driftflow
