#pragma once
// What the ar_kalman node carries from one message to the next, and how a
// checkpoint saves and restores it (docs/checkpoint.md). The node keeps
// these members in this base, so that a member added here is one the
// checkpoint has to cover, and the round trip is tested without the engine
// (tests/ar_kalman). Only the node's live-figures clock stays outside: a
// resumed run publishes anew.
#include <driftflow/messages.pb.h>

#include <cstddef>
#include <cstdint>
#include <driftflow/batch.hpp>
#include <driftflow/state.hpp>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "kalman_filter.hpp"
#include "model_reading.hpp"

namespace ar_kalman {

struct NodeState {
  // Of the stream, from its first batch.
  unsigned channels_ = 1;
  double rate_ = 0.0;
  std::string unit_;
  bool waiting_for_model_ = false;
  bool emit_innovation_ = false;
  bool input_ended_ = false;
  bool model_ended_ = false;
  bool said_buffering_ = false;
  // The latest model received on `model`, and how it was read.
  std::optional<driftflow::msg::ModelUpdate> model_;
  ModelReading reading_;  // of model_
  unsigned models_received_ = 0;
  // Only after restore(): the held batches rebuilt from their saved
  // contents live here (declared before pending_, so it outlives them).
  std::unique_ptr<driftflow::BatchPool> restored_pool_;
  // Batches held until there is a model, in order.
  std::vector<driftflow::BatchPtr> pending_;
  std::size_t pending_samples_ = 0;
  std::uint64_t samples_in_ = 0;
  // Autocovariances of the estimate window per channel (empty: no estimate
  // was made), reused when a later model lacks q or r.
  std::vector<std::vector<double>> autocov_;
  std::size_t estimate_used_ = 0;
  // One per channel once filtering started.
  std::vector<std::unique_ptr<KalmanFilter>> filters_;
  // Where phi, q and r came from, and the notes of the last resolution (kalman.json).
  std::vector<std::string> source_ = {"parameter", "parameter", "parameter"};
  std::vector<std::string> notes_;
};

void save(const NodeState& state, driftflow::StateWriter& out);
// Into a NodeState as freshly constructed; the filters are made anew with
// `options` (the node's, from the same parameters) and given their saved
// state. Throws std::runtime_error when the bytes do not hold a state
// save() wrote.
void restore(NodeState& state, driftflow::StateReader& in, const FilterOptions& options);

}  // namespace ar_kalman
