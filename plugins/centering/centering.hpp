#pragma once
// Mean removal for a (possibly multi-channel, interleaved) stream, per channel.
//
//   all      mean of the whole record (the study's choice). Needs the whole
//            record before the first output: the caller buffers and calls
//            finalize() at end of stream.
//   first    mean of the first N samples; samples before the N-th wait.
//   running  cumulative: subtract the mean of samples 0..k (inclusive), or
//            exponential: m_k = m_{k-1} + a (x_k - m_{k-1}), a = 1 - e^{-1/(fs T)},
//            m_0 = x_0. Causal, no waiting.
//   fixed    subtract given values (one for all channels, or one per channel).
//
// The class does the arithmetic and bookkeeping; it never stores samples.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace centering {

enum class Mode { kAll, kFirst, kRunningCumulative, kRunningExponential, kFixed };

Mode parse_mode(const std::string& mode, const std::string& running);
const char* to_string(Mode mode);

struct Config {
  Mode mode = Mode::kAll;
  unsigned channels = 1;
  std::uint64_t first_samples = 0;   // kFirst: N >= 1
  double time_constant_s = 0.0;      // kRunningExponential: T > 0
  double sample_rate_hz = 0.0;       // kRunningExponential: fs > 0
  std::vector<double> fixed_values;  // kFixed: 1 or `channels` values
};

// What was removed, for logs and centering.json.
struct Report {
  Mode mode = Mode::kAll;
  std::uint64_t samples = 0;            // samples that went through apply()
  std::uint64_t samples_in_mean = 0;    // samples the constant mean came from
  std::vector<double> mean;             // constant modes: the removed mean;
                                        // running: the last running mean
  std::vector<double> average_removed;  // mean of the values actually subtracted
};

class Centering {
 public:
  explicit Centering(Config config);  // throws std::invalid_argument on bad config

  // The constant mean is known, so apply() may be called (always true for
  // running and fixed; for first after N samples were observed; for all
  // after finalize()).
  bool ready() const { return ready_; }
  // Feeds samples to the mean estimate (all, first); no-op for other modes.
  // Returns how many samples of `values` were used (first: at most N in total).
  std::size_t observe(std::span<const double> values);
  // End of stream: all/first take the mean of what was observed (first with
  // fewer than N samples too; Report::samples_in_mean tells). Throws
  // std::runtime_error if no sample was observed in a mode that needs one.
  void finalize();
  // Centers interleaved samples in place. Requires ready().
  void apply(std::span<double> values);

  Report report() const;
  const Config& config() const { return config_; }

  // Everything observe(), apply(), finalize() and report() carry from one
  // call to the next, for checkpoints: a Centering built from the same
  // Config and given a snapshot goes on exactly (bit for bit) as the one it
  // was taken from. The rest (alpha) follows from the Config.
  struct Snapshot {
    bool ready = false;
    std::uint64_t observed = 0;
    std::uint64_t applied = 0;
    std::vector<double> sum, compensation;
    std::vector<int> sum_exponent;
    std::vector<double> mean;
    std::vector<double> average_removed;
  };
  Snapshot snapshot() const;
  // Throws std::invalid_argument when the snapshot does not fit the Config
  // (another channel count, more observed samples than `first` uses).
  void restore(Snapshot snapshot);

 private:
  void compute_mean();
  Config config_;
  bool ready_ = false;
  std::uint64_t observed_ = 0;
  std::uint64_t applied_ = 0;
  void add(std::size_t channel, double x);
  // Neumaier-compensated sums of x * 2^-sum_exponent_: the exponent grows
  // (by exact powers of two) only when a sum would overflow, so records of
  // values near 1e305 have a finite mean and ordinary ones the same bits.
  std::vector<double> sum_, compensation_;
  std::vector<int> sum_exponent_;
  std::vector<double> mean_;
  // Running mean of the removed values (a sum of them overflows where the
  // mean is near the largest double).
  std::vector<double> average_removed_;
  double alpha_ = 0.0;
};

}  // namespace centering
