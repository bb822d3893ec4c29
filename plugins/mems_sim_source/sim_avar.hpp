#pragma once
// Exact expected Allan variances of the simulator's terms as it samples
// them (mems_sim.hpp), at averaging factor m (tau = m / fs, clusters of m
// samples, the overlapping or the non-overlapping estimator alike: both
// have the same expectation). Derived from each term's autocovariance, not
// from the simulator's output, so tests can use them as independent
// references; docs/noise_model.md gives the derivations.
#include <cstdint>
#include <vector>

#include "mems_sim.hpp"

namespace mems_sim {

// White noise of density N sampled at fs (per-sample variance N^2 fs):
// N^2 fs / m = N^2 / tau.
double white_avar(double density, double sample_rate_hz, std::uint64_t m);

// The sampled rate random walk, step std s = K / sqrt(fs):
// s^2 (2 m^2 + 1) / (6 m), which tends to K^2 tau / 3.
double rate_random_walk_avar(double density, double sample_rate_hz, std::uint64_t m);

// The ramp R t_k: cluster means differ by exactly R tau, so R^2 tau^2 / 2.
double rate_ramp_avar(double rate, double sample_rate_hz, std::uint64_t m);

// One sampled first-order Gauss-Markov term, autocovariance sigma^2 phi^|h|,
// exactly: with lambda = -ln phi (0 < phi < 1) and x = m lambda,
//   sigma^2 [2 m (sinh lambda - lambda) + h(x)] / (4 m^2 sinh^2(lambda / 2)),
//   h(x) = 2x - 3 + 4 e^{-x} - e^{-2x},
// both parts evaluated without cancellation; for phi <= 0 the equivalent
//   sigma^2 [m (1 + phi) / (1 - phi) - phi (1 - phi^m)(3 - phi^m) / (1 - phi)^2] / m^2.
double gauss_markov_avar(const GaussMarkov& term, std::uint64_t m);

// The continuous-time Gauss-Markov process of correlation time T at tau:
// 2 sigma^2 T / tau [1 - T / (2 tau) (3 - 4 e^{-tau/T} + e^{-2 tau/T})]
// = sigma^2 h(tau/T) / (tau/T)^2. The sampled term tends to it as fs T grows.
double gauss_markov_avar_continuous(double sigma, double correlation_time_s, double tau_s);

// Rounding to a step Delta, modelled as independent uniform errors (valid
// when the noise before rounding is larger than about Delta): Delta^2 / (12 m).
double quantization_avar(double step, std::uint64_t m);

// The IEEE 952 flicker floor the bias-instability bank approximates:
// B^2 2 ln2 / pi (ADEV 0.664 B).
double flicker_floor_avar(double coefficient);

// The bank's terms are bias_instability_bank(B, band, fs) (mems_sim.hpp);
// this sums their exact Allan variances.
double bias_instability_bank_avar(double coefficient, const CorrelationBand& band,
                                  double sample_rate_hz, std::uint64_t m);

// Expected Allan variance of one channel of `model` at m: the sum over its
// independent terms (white, AR drift, Gauss-Markov terms, bank, rate random
// walk, ramp, and quantization as above). The bias cancels; the pendulum is
// not part of a channel model.
double channel_avar(const ChannelModel& model, double sample_rate_hz, std::uint64_t m);

}  // namespace mems_sim
