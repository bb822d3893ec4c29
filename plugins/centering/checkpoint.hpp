#pragma once
// What the centering node carries from one message to the next, and how a
// checkpoint saves and restores it (docs/checkpoint.md). The node keeps
// these members in this base, so that a member added here is one the
// checkpoint has to cover, and the round trip is tested without the engine
// (tests/centering).
#include <driftflow/batch.hpp>
#include <driftflow/state.hpp>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "centering.hpp"

namespace centering {

struct NodeState {
  // Of the stream, from its first batch.
  unsigned channels_ = 1;
  double rate_ = 0.0;
  std::string unit_;
  // Built on the first batch (its Config is saved with it).
  std::optional<Centering> center_;
  // Only after restore(): the held batches rebuilt from their saved
  // contents live here (declared before pending_, so it outlives them).
  std::unique_ptr<driftflow::BatchPool> restored_pool_;
  // Batches held until the mean is known (modes all, first), in order.
  std::vector<driftflow::BatchPtr> pending_;
};

void save(const NodeState& state, driftflow::StateWriter& out);
// Into a NodeState as freshly constructed; throws std::runtime_error when the
// bytes do not hold a state save() wrote.
void restore(NodeState& state, driftflow::StateReader& in);

}  // namespace centering
