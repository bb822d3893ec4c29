#include "filter_state.hpp"

#include <algorithm>
#include <cstdint>
#include <driftflow/batch_state.hpp>
#include <stdexcept>
#include <string>

namespace ar_kalman {
namespace {

using driftflow::StateReader;
using driftflow::StateWriter;

void save_texts(StateWriter& out, const std::vector<std::string>& texts) {
  out.value<std::uint64_t>(texts.size());
  for (const auto& t : texts) out.text(t);
}

std::vector<std::string> restore_texts(StateReader& in) {
  // Each text takes at least its 8-byte length: a damaged count fails here.
  const auto n = in.count(sizeof(std::uint64_t), "texts");
  std::vector<std::string> texts;
  for (std::uint64_t i = 0; i < n; ++i) texts.push_back(in.text());
  return texts;
}

void save_filter(StateWriter& out, const KalmanFilter& f) {
  const ArModel& m = f.model();
  out.values(m.phi);
  out.value(m.q);
  out.value(m.r);
  const FilterSnapshot s = f.snapshot();
  out.values(s.x);
  out.values(s.p);
  out.values(s.p_prior);
  out.values(s.k);
  out.value(s.steady_prior);
  out.flag(s.converged);
}

// make_filter() with the model in use (its matrices and, for a steady gain,
// the Riccati solution follow from it), then the saved recursion state.
std::unique_ptr<KalmanFilter> restore_filter(StateReader& in, const FilterOptions& options) {
  ArModel m;
  m.phi = in.values<double>();
  m.q = in.value<double>();
  m.r = in.value<double>();
  FilterSnapshot s;
  s.x = in.values<double>();
  s.p = in.values<double>();
  s.p_prior = in.values<double>();
  s.k = in.values<double>();
  s.steady_prior = in.value<double>();
  s.converged = in.flag("a filter's converged flag");
  try {
    std::unique_ptr<KalmanFilter> f = make_filter(m, options);
    f->restore(s);
    return f;
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("saved filter: ") + e.what());
  }
}

}  // namespace

void save(const NodeState& state, StateWriter& out) {
  out.value(state.channels_);
  out.value(state.rate_);
  out.text(state.unit_);
  out.flag(state.waiting_for_model_);
  out.flag(state.emit_innovation_);
  out.flag(state.input_ended_);
  out.flag(state.model_ended_);
  out.flag(state.said_buffering_);
  out.flag(state.model_.has_value());
  // Protobuf keeps every double exactly.
  if (state.model_) out.text(state.model_->SerializeAsString());
  out.values(state.reading_.phi);
  out.value(state.reading_.q);
  out.value(state.reading_.r);
  out.text(state.reading_.form);
  out.text(state.reading_.note);
  out.value(state.models_received_);
  out.value<std::uint64_t>(state.pending_.size());
  for (const driftflow::BatchPtr& b : state.pending_) driftflow::save_batch(out, *b);
  out.value<std::uint64_t>(state.pending_samples_);
  out.value(state.samples_in_);
  out.value<std::uint64_t>(state.autocov_.size());
  for (const auto& c : state.autocov_) out.values(c);
  out.value<std::uint64_t>(state.estimate_used_);
  out.value<std::uint64_t>(state.filters_.size());
  for (const auto& f : state.filters_) save_filter(out, *f);
  save_texts(out, state.source_);
  save_texts(out, state.notes_);
}

void restore(NodeState& state, StateReader& in, const FilterOptions& options) {
  state.channels_ = in.value<unsigned>();
  state.rate_ = in.value<double>();
  state.unit_ = in.text();
  state.waiting_for_model_ = in.flag("waiting_for_model");
  state.emit_innovation_ = in.flag("emit_innovation");
  state.input_ended_ = in.flag("input_ended");
  state.model_ended_ = in.flag("model_ended");
  state.said_buffering_ = in.flag("said_buffering");
  state.model_.reset();
  if (in.flag("the model's presence flag")) {
    driftflow::msg::ModelUpdate model;
    if (!model.ParseFromString(in.text())) {
      throw std::runtime_error("saved state: the model received does not parse");
    }
    state.model_ = std::move(model);
  }
  state.reading_.phi = in.values<double>();
  state.reading_.q = in.value<double>();
  state.reading_.r = in.value<double>();
  state.reading_.form = in.text();
  state.reading_.note = in.text();
  state.models_received_ = in.value<unsigned>();
  // Each held batch takes at least its 8-byte value count.
  const auto held = in.count(sizeof(std::uint64_t), "held batches");
  if (held > 0) state.restored_pool_ = std::make_unique<driftflow::BatchPool>();
  state.pending_.clear();
  for (std::uint64_t i = 0; i < held; ++i) {
    state.pending_.push_back(driftflow::restore_batch(in, *state.restored_pool_));
  }
  state.pending_samples_ = static_cast<std::size_t>(in.value<std::uint64_t>());
  state.samples_in_ = in.value<std::uint64_t>();
  // One autocovariance run (at least its 8-byte length) per channel.
  const auto channels = in.count(sizeof(std::uint64_t), "autocovariance channels");
  if (channels != 0 && channels != state.channels_) {
    throw std::runtime_error("saved state: " + std::to_string(channels) + " autocovariances for " +
                             std::to_string(state.channels_) + " channels");
  }
  state.autocov_.clear();
  for (std::uint64_t c = 0; c < channels; ++c) state.autocov_.push_back(in.values<double>());
  state.estimate_used_ = static_cast<std::size_t>(in.value<std::uint64_t>());
  // A filter takes at least its five runs' lengths and three doubles.
  const auto filters = in.count(8 * sizeof(std::uint64_t), "filters");
  if (filters != 0 && filters != state.channels_) {
    throw std::runtime_error("saved state: " + std::to_string(filters) + " filters for " +
                             std::to_string(state.channels_) + " channels");
  }
  state.filters_.clear();
  for (std::uint64_t c = 0; c < filters; ++c) state.filters_.push_back(restore_filter(in, options));
  state.source_ = restore_texts(in);
  state.notes_ = restore_texts(in);
  if (state.source_.size() != 3) {
    throw std::runtime_error("saved state: " + std::to_string(state.source_.size()) +
                             " sources instead of phi, q, r");
  }
  if (in.remaining() != 0) {
    throw std::runtime_error("saved ar_kalman state has " + std::to_string(in.remaining()) +
                             " bytes more than it uses");
  }
}

}  // namespace ar_kalman
