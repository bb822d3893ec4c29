#include "latency_recorder.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <utility>

namespace null_sink {
namespace {

constexpr double kDayUs = 86400e6;

}  // namespace

bool LatencyRecorder::add(std::int64_t first_timestamp_ns, std::uint64_t samples,
                          double sample_rate_hz, std::int64_t arrival_ns) {
  double last_ns = static_cast<double>(first_timestamp_ns);
  if (samples > 1 && sample_rate_hz > 0) {
    last_ns += static_cast<double>(samples - 1) / sample_rate_hz * 1e9;
  }
  const double latency_us = (static_cast<double>(arrival_ns) - last_ns) * 1e-3;
  if (!(latency_us >= 0 && latency_us < kDayUs)) {
    ++rejected_;
    return false;
  }
  if (latencies_us_.size() >= capacity_) {
    ++skipped_;
    return true;
  }
  latencies_us_.push_back(latency_us);
  return true;
}

void LatencyRecorder::restore(std::vector<double> latencies_us, std::size_t skipped,
                              std::size_t rejected) {
  if (latencies_us.size() > capacity_) {
    throw std::runtime_error("saved latencies: " + std::to_string(latencies_us.size()) +
                             " batches, more than the capacity of " + std::to_string(capacity_));
  }
  latencies_us_ = std::move(latencies_us);
  skipped_ = skipped;
  rejected_ = rejected;
}

std::optional<LatencySummary> LatencyRecorder::summary() const {
  if (latencies_us_.empty()) return std::nullopt;
  std::vector<double> sorted = latencies_us_;
  LatencySummary s;
  s.batches = sorted.size();
  s.mean_us = std::accumulate(sorted.begin(), sorted.end(), 0.0) / static_cast<double>(s.batches);
  s.p50_us = percentile(sorted, 50);
  s.p99_us = percentile(sorted, 99);
  s.max_us = sorted.back();
  return s;
}

double percentile(std::vector<double>& values, double q) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const double rank = q / 100.0 * static_cast<double>(values.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(rank));
  const std::size_t above = std::min(below + 1, values.size() - 1);
  const double fraction = rank - static_cast<double>(below);
  return values[below] + (values[above] - values[below]) * fraction;
}

}  // namespace null_sink
