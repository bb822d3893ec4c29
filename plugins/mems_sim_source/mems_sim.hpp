#pragma once
// A seedable MEMS inertial sensor simulator: `channels` accelerometer
// channels followed by `gyro_channels` gyroscope channels, each group with
// its own noise model (docs/noise_model.md describes it term by term, with
// the Allan signature each produces; sim_avar.hpp gives the exact Allan
// variances). Each channel is
//
//   y_k = Q( bias + w_k + a_k + sum_j g_jk + sum_i b_ik + r_k + R t_k + p(t_k) )   t_k = k / fs
//
//   w   white noise, std  N * sqrt(fs)             (N: density, unit/sqrt(Hz))
//   a   AR(1) / first-order Gauss-Markov drift, stationary std sigma_a
//   g_j bias-instability Gauss-Markov terms, correlation time T_j, std sigma_j
//   b_i the bias-instability bank: Gauss-Markov terms log-spaced over a band
//       of correlation times whose sum has the flicker floor of coefficient B
//   r   rate random walk, increment std  K / sqrt(fs)  (K: unit/s/sqrt(Hz))
//   R   rate ramp, unit/s
//   p   optional damped pendulum x0 e^{-alpha t} cos(omega t + phase)
//       (accelerometer channels only)
//   Q   rounding to a quantization step (none when the step is 0)
//
// Every term of every channel draws from its own engine, seeded from (seed,
// channel, term), so switching a term on or off leaves the others unchanged,
// adding gyro channels leaves the accelerometer channels unchanged, and the
// samples do not depend on how they are split into batches.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "normal_stream.hpp"

namespace mems_sim {

// A first-order Gauss-Markov process sampled at fs: x_k = phi x_{k-1} + e_k,
// with stationary standard deviation sigma (innovation std sigma*sqrt(1-phi^2)).
struct GaussMarkov {
  double phi = 0.0;
  double sigma = 0.0;
};

// phi = exp(-1 / (fs * T)) for a correlation time T in seconds.
double phi_from_correlation_time(double correlation_time_s, double sample_rate_hz);

struct Pendulum {
  double x0 = 0.0;     // amplitude; 0 switches the pendulum off
  double alpha = 0.0;  // damping, 1/s
  double omega = 0.0;  // angular frequency, rad/s
  double phase = 0.0;  // rad
};

// Shortest and longest correlation time of the bias-instability bank, s.
struct CorrelationBand {
  double shortest_s = 0.1;
  double longest_s = 1000.0;
};

// The noise model shared by every channel of one sensor group.
struct ChannelModel {
  double bias = 0.0;
  double white_density = 0.0;                 // N, unit/sqrt(Hz)
  GaussMarkov ar_drift;                       // sigma 0 = off
  std::vector<GaussMarkov> bias_instability;  // explicit Gauss-Markov terms
  // B, unit: the IEEE 952 bias-instability coefficient of a flicker floor
  // AVAR = B^2 2 ln2 / pi, synthesised by bias_instability_bank(); 0 = off.
  double bias_instability_coefficient = 0.0;
  CorrelationBand bias_instability_band;
  double rate_random_walk = 0.0;  // K, unit/s/sqrt(Hz)
  double rate_ramp = 0.0;         // R, unit/s
  double quantization_step = 0.0;
};

inline constexpr unsigned kMaxChannels = 4096;
inline constexpr unsigned kMaxGyroChannels = 64;

// The accelerometer model is the ChannelModel base, so code written before
// gyro channels existed (c.white_density = ...) keeps its meaning.
struct SimConfig : ChannelModel {
  double sample_rate_hz = 100.0;
  std::uint64_t samples = 0;
  unsigned channels = 1;  // accelerometer channels, interleaved first
  std::uint64_t seed = 1;
  Pendulum pendulum;           // accelerometer channels only
  unsigned gyro_channels = 0;  // after the accelerometer channels
  ChannelModel gyro;

  unsigned total_channels() const { return channels + gyro_channels; }
  // The model of interleaved channel index c (accelerometers, then gyros).
  const ChannelModel& model_of(unsigned c) const {
    return c < channels ? static_cast<const ChannelModel&>(*this) : gyro;
  }
};

// Throws std::invalid_argument naming the field when a value is out of range.
void validate(const SimConfig& config);

// A batch of batch_size samples holds batch_size * total_channels values,
// and the framework sizes its buffers with an int: refuse (naming
// batch_size, channels and gyro_channels) batches above kMaxBatchValues.
inline constexpr std::uint64_t kMaxBatchValues = std::uint64_t{1} << 26;
void validate_batch_size(const SimConfig& config, std::uint64_t batch_size);

// The batches' unit string: the accelerometer unit alone without gyro
// channels (as before gyro channels existed), otherwise one unit per channel
// joined with commas, which the Allan sink reads as per-channel units.
// Throws std::invalid_argument when a unit itself contains a comma then.
std::string stream_unit(const SimConfig& config, const std::string& unit,
                        const std::string& gyro_unit);

// The bias-instability bank of a model (B = bias_instability_coefficient,
// band) at sample rate fs: n = min(kMaxBankTerms, ceil(kBankTermsPerOctave *
// log2(longest/shortest)) + 1) terms, T_i = shortest * r^i up to longest,
// each with sigma^2 = B^2 ln(r) / pi so that the sum of their spectra
// approximates the flicker spectrum B^2 / (2 pi f) (derivation in
// docs/noise_model.md). Empty when B is 0.
inline constexpr double kBankTermsPerOctave = 2.0;
inline constexpr std::size_t kMaxBankTerms = 64;
std::vector<GaussMarkov> bias_instability_bank(double coefficient, const CorrelationBand& band,
                                               double sample_rate_hz);

// Stream identifiers used for seeding; part of the documented model, so a
// reimplementation (tests/mems_sim_source/reference_stream.py) can follow it.
// Explicit Gauss-Markov terms use 3 .. 3 + kMaxGaussMarkovTerms - 1 (= 34),
// the bank's terms kFirstBankTerm .. kFirstBankTerm + kMaxBankTerms - 1.
inline constexpr std::size_t kMaxGaussMarkovTerms = 32;
enum Term : std::uint64_t {
  kWhiteTerm = 0,
  kArTerm = 1,
  kRrwTerm = 2,
  kFirstGmTerm = 3,
  kFirstBankTerm = 35,
};
static_assert(kFirstGmTerm + kMaxGaussMarkovTerms <= kFirstBankTerm, "term seeds collide");
static_assert(kFirstBankTerm + kMaxBankTerms <= 256, "term_seed gives terms 8 bits");
// Channel c is the interleaved index: gyro channel j is channels + j.
std::uint64_t term_seed(std::uint64_t seed, unsigned channel, std::uint64_t term);

class Simulator {
 public:
  explicit Simulator(SimConfig config);

  // Writes the next min(count, remaining()) samples, interleaved by channel,
  // into `out` (which must hold count * total_channels() values); returns how many.
  std::size_t generate(std::span<double> out, std::size_t count);

  std::uint64_t produced() const { return produced_; }
  std::uint64_t remaining() const { return config_.samples - produced_; }
  const SimConfig& config() const { return config_; }

  // Checkpoints: the position and the state of every term of every channel,
  // as text. restore_state() on a Simulator built from the same config
  // makes it generate exactly the samples this one would generate next;
  // it throws std::runtime_error on text that does not fit the config.
  std::string save_state() const;
  void restore_state(const std::string& state);

 private:
  struct GmState {
    GaussMarkov model;
    double innovation_std = 0.0;
    double x = 0.0;
    NormalStream normal;
  };
  // What the channels of one group (accelerometer or gyro) share.
  struct Group {
    double white_std = 0.0;
    double rrw_step_std = 0.0;
    std::vector<GaussMarkov> bank;
    bool pendulum = false;
  };
  struct ChannelState {
    NormalStream white;
    GmState ar;
    std::vector<GmState> gm;
    std::vector<GmState> bank;
    NormalStream rrw;
    double rrw_value = 0.0;
  };
  static GmState make_gm(const GaussMarkov& model, std::uint64_t seed);
  static double step(GmState& gm);
  Group make_group(const ChannelModel& model, bool pendulum) const;

  SimConfig config_;
  Group groups_[2];  // accelerometer, gyro
  std::vector<ChannelState> channels_;
  std::uint64_t produced_ = 0;
};

}  // namespace mems_sim
