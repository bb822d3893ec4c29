#include "checkpoint.hpp"

#include <algorithm>
#include <cstdint>
#include <driftflow/batch_state.hpp>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

namespace centering {
namespace {

using driftflow::StateReader;
using driftflow::StateWriter;
using ModeValue = std::underlying_type_t<Mode>;

void save_config(StateWriter& out, const Config& c) {
  out.value<ModeValue>(static_cast<ModeValue>(c.mode));
  out.value(c.channels);
  out.value(c.first_samples);
  out.value(c.time_constant_s);
  out.value(c.sample_rate_hz);
  out.values(c.fixed_values);
}

Config restore_config(StateReader& in) {
  Config c;
  const auto mode = in.value<ModeValue>();
  if (mode < static_cast<ModeValue>(Mode::kAll) || mode > static_cast<ModeValue>(Mode::kFixed)) {
    throw std::runtime_error("saved state: centering mode " + std::to_string(mode) +
                             " is not one of the modes");
  }
  c.mode = static_cast<Mode>(mode);
  c.channels = in.value<unsigned>();
  // The Centering constructor allocates five vectors of `channels`; the
  // snapshot that follows holds five of them too (a double or an int per
  // channel each), so a channel count the remaining bytes cannot hold is
  // not one save() wrote.
  if (c.channels > in.remaining() / sizeof(double)) {
    throw std::runtime_error("saved state: " + std::to_string(c.channels) +
                             " channels, more than its " + std::to_string(in.remaining()) +
                             " remaining bytes can hold");
  }
  c.first_samples = in.value<std::uint64_t>();
  c.time_constant_s = in.value<double>();
  c.sample_rate_hz = in.value<double>();
  c.fixed_values = in.values<double>();
  return c;
}

void save_snapshot(StateWriter& out, const Centering::Snapshot& s) {
  out.flag(s.ready);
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
  s.ready = in.flag("the centering's ready flag");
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
  out.flag(state.center_.has_value());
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
  if (in.flag("the centering's presence flag")) {
    try {
      Config config = restore_config(in);
      if (config.channels != state.channels_) {
        throw std::runtime_error("saved state: centering of " + std::to_string(config.channels) +
                                 " channels in a stream of " + std::to_string(state.channels_));
      }
      state.center_.emplace(std::move(config));
      state.center_->restore(restore_snapshot(in));
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("saved centering state: ") + e.what());
    }
  }
  const auto held = in.value<std::uint64_t>();
  // Each held batch takes at least its 8-byte value count.
  if (held > in.remaining() / sizeof(std::uint64_t)) {
    throw std::runtime_error("saved state is shorter than the " + std::to_string(held) +
                             " held batches it announces");
  }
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
