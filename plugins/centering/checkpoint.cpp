#include "checkpoint.hpp"

#include <algorithm>
#include <driftflow/batch_state.hpp>
#include <stdexcept>

namespace centering {
namespace {

using driftflow::StateReader;
using driftflow::StateWriter;

void save_config(StateWriter& out, const Config& c) {
  out.value(c.mode);
  out.value(c.channels);
  out.value(c.first_samples);
  out.value(c.time_constant_s);
  out.value(c.sample_rate_hz);
  out.values(c.fixed_values);
}

Config restore_config(StateReader& in) {
  Config c;
  c.mode = in.value<Mode>();
  c.channels = in.value<unsigned>();
  c.first_samples = in.value<std::uint64_t>();
  c.time_constant_s = in.value<double>();
  c.sample_rate_hz = in.value<double>();
  c.fixed_values = in.values<double>();
  return c;
}

void save_snapshot(StateWriter& out, const Centering::Snapshot& s) {
  out.value(s.ready);
  out.value(s.observed);
  out.value(s.applied);
  out.values(s.sum);
  out.values(s.compensation);
  out.values(s.sum_exponent);
  out.values(s.mean);
  out.values(s.average_removed);
}

Centering::Snapshot restore_snapshot(StateReader& in) {
  Centering::Snapshot s;
  s.ready = in.value<bool>();
  s.observed = in.value<std::uint64_t>();
  s.applied = in.value<std::uint64_t>();
  s.sum = in.values<double>();
  s.compensation = in.values<double>();
  s.sum_exponent = in.values<int>();
  s.mean = in.values<double>();
  s.average_removed = in.values<double>();
  return s;
}

}  // namespace

void save(const NodeState& state, StateWriter& out) {
  out.value(state.channels_);
  out.value(state.rate_);
  out.text(state.unit_);
  out.value(state.center_.has_value());
  if (state.center_) {
    save_config(out, state.center_->config());
    save_snapshot(out, state.center_->snapshot());
  }
  out.value<std::uint64_t>(state.pending_.size());
  for (const driftflow::BatchPtr& b : state.pending_) driftflow::save_batch(out, *b);
}

void restore(NodeState& state, StateReader& in) {
  state.channels_ = in.value<unsigned>();
  state.rate_ = in.value<double>();
  state.unit_ = in.text();
  if (in.value<bool>()) {
    try {
      state.center_.emplace(restore_config(in));
      state.center_->restore(restore_snapshot(in));
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("saved centering state: ") + e.what());
    }
  }
  const auto held = in.value<std::uint64_t>();
  if (held > 0) state.restored_pool_ = std::make_unique<driftflow::BatchPool>();
  state.pending_.clear();
  for (std::uint64_t i = 0; i < held; ++i) {
    state.pending_.push_back(driftflow::restore_batch(in, *state.restored_pool_));
  }
  if (in.remaining() != 0) {
    throw std::runtime_error("saved centering state has " + std::to_string(in.remaining()) +
                             " bytes more than it uses");
  }
}

}  // namespace centering
