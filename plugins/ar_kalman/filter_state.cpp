#include "filter_state.hpp"

#include <algorithm>
#include <driftflow/batch_state.hpp>
#include <stdexcept>

namespace ar_kalman {
namespace {

using driftflow::StateReader;
using driftflow::StateWriter;

void save_texts(StateWriter& out, const std::vector<std::string>& texts) {
  out.value<std::uint64_t>(texts.size());
  for (const auto& t : texts) out.text(t);
}

std::vector<std::string> restore_texts(StateReader& in) {
  const auto n = in.value<std::uint64_t>();
  std::vector<std::string> texts;
  // Each text takes at least its 8-byte length: a damaged count fails here.
  if (n > in.remaining() / sizeof(std::uint64_t)) {
    throw std::runtime_error("saved state is shorter than the " + std::to_string(n) +
                             " texts it announces");
  }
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
  out.value(s.converged);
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
  s.converged = in.value<bool>();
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
  out.value(state.waiting_for_model_);
  out.value(state.emit_innovation_);
  out.value(state.input_ended_);
  out.value(state.model_ended_);
  out.value(state.said_buffering_);
  out.value(state.model_.has_value());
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
  state.waiting_for_model_ = in.value<bool>();
  state.emit_innovation_ = in.value<bool>();
  state.input_ended_ = in.value<bool>();
  state.model_ended_ = in.value<bool>();
  state.said_buffering_ = in.value<bool>();
  state.model_.reset();
  if (in.value<bool>()) {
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
  const auto held = in.value<std::uint64_t>();
  if (held > 0) state.restored_pool_ = std::make_unique<driftflow::BatchPool>();
  state.pending_.clear();
  for (std::uint64_t i = 0; i < held; ++i) {
    state.pending_.push_back(driftflow::restore_batch(in, *state.restored_pool_));
  }
  state.pending_samples_ = static_cast<std::size_t>(in.value<std::uint64_t>());
  state.samples_in_ = in.value<std::uint64_t>();
  const auto channels = in.value<std::uint64_t>();
  state.autocov_.clear();
  for (std::uint64_t c = 0; c < channels; ++c) state.autocov_.push_back(in.values<double>());
  state.estimate_used_ = static_cast<std::size_t>(in.value<std::uint64_t>());
  const auto filters = in.value<std::uint64_t>();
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
