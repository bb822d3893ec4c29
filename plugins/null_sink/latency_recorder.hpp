#pragma once
// How late samples reach a sink: per batch, the arrival time minus the
// timestamp of the batch's last sample, both on the host's monotonic clock
// (live sources stamp with it: serial_source host timestamps,
// mems_sim_source realtime). Percentiles as numpy.percentile's default
// (linear between order statistics).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace null_sink {

struct LatencySummary {
  std::size_t batches = 0;  // measured (at most the recorder's capacity)
  double p50_us = 0;
  double p99_us = 0;
  double max_us = 0;
  double mean_us = 0;
};

class LatencyRecorder {
 public:
  explicit LatencyRecorder(std::size_t capacity = 1'000'000) : capacity_(capacity) {}

  // A batch of `samples` whose first sample is stamped `first_timestamp_ns`
  // arrived at `arrival_ns`. Returns false (and records nothing) when the
  // timestamps cannot be on this clock: a negative or a day-long latency.
  bool add(std::int64_t first_timestamp_ns, std::uint64_t samples, double sample_rate_hz,
           std::int64_t arrival_ns);

  std::size_t skipped() const { return skipped_; }    // beyond the capacity
  std::size_t rejected() const { return rejected_; }  // not on this clock
  // nullopt when nothing was recorded.
  std::optional<LatencySummary> summary() const;

  // For checkpoints: what was recorded, and the same put back (throws
  // std::runtime_error when it is more than the capacity holds).
  const std::vector<double>& latencies_us() const { return latencies_us_; }
  void restore(std::vector<double> latencies_us, std::size_t skipped, std::size_t rejected);

 private:
  std::size_t capacity_;
  std::vector<double> latencies_us_;
  std::size_t skipped_ = 0;
  std::size_t rejected_ = 0;
};

// numpy.percentile(values, q) with the default 'linear' method; `values`
// is sorted in place. Empty input gives 0.
double percentile(std::vector<double>& values, double q);

}  // namespace null_sink
