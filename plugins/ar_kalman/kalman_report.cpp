// kalman.json: what the filter used, where each of phi, q and r came from,
// the model received, and each channel's gain and prior variance.
#include "kalman_report.hpp"

#include <cstdio>

namespace ar_kalman {

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string fmt_list(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ", ") + fmt(x);
  return "[" + s + "]";
}

std::string describe_filter(const KalmanFilter& f, const FilterOptions& options) {
  const auto& m = f.model();
  if (!m.phi.empty()) return "AR(" + std::to_string(m.phi.size()) + ") state space";
  if (options.covariance == Covariance::kPaper) {
    return "AR(0), white state, paper covariance P- = P + q: gain from that recursion";
  }
  if (m.r == 0.0) return "AR(0), white state, r = 0: K = 1, z passed through";
  return "AR(0), white state: constant gain K = q / (q + r) = " + fmt(m.q / (m.q + m.r));
}

nlohmann::json kalman_report(const NodeState& state, const FilterOptions& options) {
  using nlohmann::json;
  json j;
  j["covariance"] = options.covariance == Covariance::kPaper ? "paper" : "textbook";
  j["gain"] = options.gain == Gain::kSteady ? "steady" : "adaptive";
  j["channels"] = state.channels_;
  j["unit"] = state.unit_;
  j["sample_rate_hz"] = state.rate_;
  j["samples"] = state.samples_in_;
  j["models_received"] = state.models_received_;
  j["source"] = {{"phi", state.source_[0]}, {"q", state.source_[1]}, {"r", state.source_[2]}};
  if (state.model_) {
    j["model_received"] = {
        {"form", state.reading_.form},
        {"ar", std::vector<double>(state.model_->ar().begin(), state.model_->ar().end())},
        {"ma", std::vector<double>(state.model_->ma().begin(), state.model_->ma().end())},
        {"innovation_variance", state.model_->innovation_variance()}};
  }
  json per = json::array();
  for (unsigned c = 0; c < state.channels_; ++c) {
    const auto& m = state.filters_[c]->model();
    json ch = {
        {"phi", m.phi},
        {"q", m.q},
        {"r", m.r},
        {options.gain == Gain::kSteady ? "steady_gain" : "final_gain", state.filters_[c]->gain()},
        {"prior_variance", state.filters_[c]->prior_variance()},
        {"filter", describe_filter(*state.filters_[c], options)}};
    if (!state.autocov_.empty()) {
      ch["estimation"] = {{"method", "autocovariance (ar_model.hpp)"},
                          {"samples", state.estimate_used_},
                          {"autocovariance", std::vector<double>(state.autocov_[c].begin(),
                                                                 state.autocov_[c].begin() + 4)}};
    }
    per.push_back(ch);
    if (c == 0) {  // the first channel at top level, for one-channel readers
      j["phi"] = m.phi;
      j["q"] = m.q;
      j["r"] = m.r;
      j["gain_k"] = state.filters_[c]->gain();
    }
  }
  j["per_channel"] = per;
  if (!state.notes_.empty()) j["notes"] = state.notes_;
  return j;
}

}  // namespace ar_kalman
