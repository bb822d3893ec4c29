#include "centering.hpp"

#include <cmath>
#include <stdexcept>

namespace centering {

Mode parse_mode(const std::string& mode, const std::string& running) {
  if (mode == "all") return Mode::kAll;
  if (mode == "first") return Mode::kFirst;
  if (mode == "fixed") return Mode::kFixed;
  if (mode == "running") {
    if (running == "cumulative") return Mode::kRunningCumulative;
    if (running == "exponential") return Mode::kRunningExponential;
    throw std::invalid_argument("running: expected cumulative|exponential, got '" + running + "'");
  }
  throw std::invalid_argument("mode: expected all|first|running|fixed, got '" + mode + "'");
}

const char* to_string(Mode mode) {
  switch (mode) {
    case Mode::kAll:
      return "all";
    case Mode::kFirst:
      return "first";
    case Mode::kRunningCumulative:
      return "running-cumulative";
    case Mode::kRunningExponential:
      return "running-exponential";
    case Mode::kFixed:
      return "fixed";
  }
  return "?";
}

Centering::Centering(Config config) : config_(std::move(config)) {
  const unsigned nch = config_.channels;
  if (nch == 0) throw std::invalid_argument("channels must be >= 1");
  sum_.assign(nch, 0.0);
  compensation_.assign(nch, 0.0);
  sum_exponent_.assign(nch, 0);
  mean_.assign(nch, 0.0);
  average_removed_.assign(nch, 0.0);
  switch (config_.mode) {
    case Mode::kAll:
      break;
    case Mode::kFirst:
      if (config_.first_samples == 0) throw std::invalid_argument("first_samples must be >= 1");
      break;
    case Mode::kRunningExponential:
      if (!(config_.time_constant_s > 0.0) || !std::isfinite(config_.time_constant_s)) {
        throw std::invalid_argument("time_constant_s must be > 0");
      }
      if (!(config_.sample_rate_hz > 0.0) || !std::isfinite(config_.sample_rate_hz)) {
        throw std::invalid_argument(
            "running exponential centering needs the sample rate (> 0) of the stream");
      }
      alpha_ = 1.0 - std::exp(-1.0 / (config_.sample_rate_hz * config_.time_constant_s));
      ready_ = true;
      break;
    case Mode::kRunningCumulative:
      ready_ = true;
      break;
    case Mode::kFixed: {
      const auto& v = config_.fixed_values;
      if (v.size() != 1 && v.size() != nch) {
        throw std::invalid_argument("value: expected 1 or " + std::to_string(nch) +
                                    " values (one per channel), got " + std::to_string(v.size()));
      }
      for (unsigned c = 0; c < nch; ++c) mean_[c] = v.size() == 1 ? v[0] : v[c];
      ready_ = true;
      break;
    }
  }
}

std::size_t Centering::observe(std::span<const double> values) {
  if (config_.mode != Mode::kAll && config_.mode != Mode::kFirst) return 0;
  if (ready_) return 0;
  const std::size_t nch = config_.channels;
  if (values.size() % nch != 0) {
    throw std::invalid_argument("observe: " + std::to_string(values.size()) +
                                " values is not a whole number of " + std::to_string(nch) +
                                "-channel samples");
  }
  std::size_t n = values.size() / nch;
  if (config_.mode == Mode::kFirst) {
    n = static_cast<std::size_t>(std::min<std::uint64_t>(n, config_.first_samples - observed_));
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t c = 0; c < nch; ++c) add(c, values[i * nch + c]);
  }
  observed_ += n;
  if (config_.mode == Mode::kFirst && observed_ == config_.first_samples) compute_mean();
  return n;
}

void Centering::add(std::size_t c, double x) {
  // Below 2^1000 two more terms of at most the largest double, scaled, cannot
  // overflow the sum; above it, sum and compensation are halved 64 times
  // over (exactly) and so is every value added after.
  constexpr double kLimit = 0x1p1000;
  constexpr int kStep = 64;
  double scaled = sum_exponent_[c] == 0 ? x : std::ldexp(x, -sum_exponent_[c]);
  double t = sum_[c] + scaled;
  while (!(std::abs(t) <= kLimit)) {
    sum_exponent_[c] += kStep;
    sum_[c] = std::ldexp(sum_[c], -kStep);
    compensation_[c] = std::ldexp(compensation_[c], -kStep);
    scaled = std::ldexp(x, -sum_exponent_[c]);
    t = sum_[c] + scaled;
  }
  // Neumaier summation: the sum of 10^7 values near -9.8 keeps its digits.
  compensation_[c] +=
      std::abs(sum_[c]) >= std::abs(scaled) ? (sum_[c] - t) + scaled : (scaled - t) + sum_[c];
  sum_[c] = t;
}

void Centering::compute_mean() {
  for (std::size_t c = 0; c < config_.channels; ++c) {
    mean_[c] = (sum_[c] + compensation_[c]) / static_cast<double>(observed_);
    if (sum_exponent_[c] != 0) mean_[c] = std::ldexp(mean_[c], sum_exponent_[c]);
  }
  ready_ = true;
}

void Centering::finalize() {
  if (ready_) return;
  if (observed_ == 0) {
    throw std::runtime_error(std::string("centering mode '") + to_string(config_.mode) +
                             "': the stream ended before any sample arrived, no mean to remove");
  }
  compute_mean();
}

void Centering::apply(std::span<double> values) {
  if (!ready_) throw std::logic_error("Centering::apply before the mean is known");
  const std::size_t nch = config_.channels;
  if (values.size() % nch != 0) {
    throw std::invalid_argument("apply: " + std::to_string(values.size()) +
                                " values is not a whole number of " + std::to_string(nch) +
                                "-channel samples");
  }
  const std::size_t n = values.size() / nch;
  switch (config_.mode) {
    case Mode::kAll:
    case Mode::kFirst:
    case Mode::kFixed:
      if (nch == 1) {
        // One channel: a local copy of the mean lets the compiler vectorize
        // (values and mean_ are both doubles it would otherwise assume alias).
        const double mean = mean_[0];
        for (double& v : values) v -= mean;
      } else {
        for (std::size_t i = 0; i < n; ++i) {
          for (std::size_t c = 0; c < nch; ++c) values[i * nch + c] -= mean_[c];
        }
      }
      if (n > 0) {
        const double share = static_cast<double>(n) / static_cast<double>(applied_ + n);
        for (std::size_t c = 0; c < nch; ++c)
          average_removed_[c] += (mean_[c] - average_removed_[c]) * share;
      }
      break;
    case Mode::kRunningCumulative:
      for (std::size_t i = 0; i < n; ++i) {
        const double inv_k = 1.0 / static_cast<double>(applied_ + i + 1);
        for (std::size_t c = 0; c < nch; ++c) {
          double& x = values[i * nch + c];
          mean_[c] += (x - mean_[c]) * inv_k;  // Welford update, includes x
          average_removed_[c] += (mean_[c] - average_removed_[c]) * inv_k;
          x -= mean_[c];
        }
      }
      break;
    case Mode::kRunningExponential:
      for (std::size_t i = 0; i < n; ++i) {
        const double a = (applied_ + i == 0) ? 1.0 : alpha_;  // m_0 = x_0
        const double inv_k = 1.0 / static_cast<double>(applied_ + i + 1);
        for (std::size_t c = 0; c < nch; ++c) {
          double& x = values[i * nch + c];
          mean_[c] += a * (x - mean_[c]);
          average_removed_[c] += (mean_[c] - average_removed_[c]) * inv_k;
          x -= mean_[c];
        }
      }
      break;
  }
  applied_ += n;
}

Report Centering::report() const {
  Report r;
  r.mode = config_.mode;
  r.samples = applied_;
  r.samples_in_mean = (config_.mode == Mode::kAll || config_.mode == Mode::kFirst) ? observed_ : 0;
  r.mean = mean_;
  r.average_removed = average_removed_;
  return r;
}

Centering::Snapshot Centering::snapshot() const {
  return {ready_, observed_, applied_, sum_, compensation_, sum_exponent_, mean_, average_removed_};
}

void Centering::restore(Snapshot s) {
  const std::size_t nch = config_.channels;
  for (const std::size_t size : {s.sum.size(), s.compensation.size(), s.sum_exponent.size(),
                                 s.mean.size(), s.average_removed.size()}) {
    if (size != nch) {
      throw std::invalid_argument("Centering::restore: a snapshot of " + std::to_string(size) +
                                  " channels for " + std::to_string(nch));
    }
  }
  if (config_.mode == Mode::kFirst && s.observed > config_.first_samples) {
    throw std::invalid_argument(
        "Centering::restore: " + std::to_string(s.observed) +
        " samples observed, more than first_samples = " + std::to_string(config_.first_samples));
  }
  // Running and fixed modes are ready from the start; only all/first wait.
  const bool waits = config_.mode == Mode::kAll || config_.mode == Mode::kFirst;
  if (!waits && !s.ready) throw std::invalid_argument("Centering::restore: not ready");
  ready_ = s.ready;
  observed_ = s.observed;
  applied_ = s.applied;
  sum_ = std::move(s.sum);
  compensation_ = std::move(s.compensation);
  sum_exponent_ = std::move(s.sum_exponent);
  mean_ = std::move(s.mean);
  average_removed_ = std::move(s.average_removed);
}

}  // namespace centering
