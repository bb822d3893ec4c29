// The bias-instability term of the noise fit on a record of the simulator
// (mems_sim_source's core): white noise, a flicker floor synthesised by its
// Gauss-Markov bank, and a rate random walk. The reference is the closed
// form of each simulated term (mems_sim::*_avar, derived from the terms'
// autocovariances), not the simulator's output.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "allan_curve.hpp"
#include "mems_sim.hpp"
#include "noise_fit.hpp"
#include "sim_avar.hpp"

namespace {

using allan::NoiseTerm;

TEST(NoiseFitBias, RecoversNBAndKOfASimulatedChannelWithinThreeStandardErrors) {
  mems_sim::SimConfig config;
  config.sample_rate_hz = 100.0;
  config.samples = std::uint64_t{1} << 21;  // 5.8 h
  config.seed = 2026;
  config.bias = -9.80665;
  config.white_density = 1e-3;  // crosses the floor near 230 s
  config.bias_instability_coefficient = 1e-4;
  // A band well beyond the taus of the record, so that the bank's floor is
  // flat where it is seen (docs/noise_model.md: within 1.4 % of the IEEE
  // floor over the band's interior).
  config.bias_instability_band = {0.01, 1e6};
  config.rate_random_walk = 2.1e-6;  // crosses the floor near 3000 s
  mems_sim::Simulator sim(config);
  std::vector<double> y(config.samples);
  sim.generate(y, y.size());

  const auto curve = allan::compute_curve(std::move(y), config.sample_rate_hz, {});
  const auto fit = allan::fit_noise_model(curve);

  const auto& n = fit.term(NoiseTerm::kWhite);
  const auto& b = fit.term(NoiseTerm::kBiasInstability);
  const auto& k = fit.term(NoiseTerm::kRateRandomWalk);
  ASSERT_TRUE(n.resolved);
  ASSERT_TRUE(b.resolved);
  ASSERT_TRUE(k.resolved);
  EXPECT_NEAR(n.value, config.white_density, 3 * n.std_error);
  EXPECT_NEAR(k.value, config.rate_random_walk, 3 * k.std_error);
  // The bank's own floor at the taus where the fit says B dominates, from
  // its closed form: the B a perfect fit of this record would find.
  ASSERT_GT(b.dominant_points, 0u);
  double floor = 0.0;
  int points = 0;
  for (const auto& p : curve.points) {
    if (p.tau < b.dominant_tau_first || p.tau > b.dominant_tau_last) continue;
    floor += mems_sim::bias_instability_bank_avar(config.bias_instability_coefficient,
                                                  config.bias_instability_band,
                                                  config.sample_rate_hz, p.m);
    ++points;
  }
  const double b_of_bank = std::sqrt(floor / points / (2 * std::numbers::ln2 / std::numbers::pi));
  EXPECT_NEAR(b_of_bank, config.bias_instability_coefficient,
              0.01 * config.bias_instability_coefficient);
  EXPECT_NEAR(b.value, b_of_bank, 3 * b.std_error);
  EXPECT_LT(b.std_error, 0.3 * b.value);
  // The fit's AVAR per term against each term's closed form where it dominates.
  for (const auto& p : curve.points) {
    const std::uint64_t m = p.m;
    if (p.tau >= n.dominant_tau_first && p.tau <= n.dominant_tau_last) {
      EXPECT_NEAR(fit.term_avar(NoiseTerm::kWhite, p.tau) /
                      mems_sim::white_avar(config.white_density, config.sample_rate_hz, m),
                  1.0, 6 * n.std_error / n.value)
          << "tau " << p.tau;
    }
    if (p.tau >= k.dominant_tau_first && p.tau <= k.dominant_tau_last) {
      EXPECT_NEAR(
          fit.term_avar(NoiseTerm::kRateRandomWalk, p.tau) /
              mems_sim::rate_random_walk_avar(config.rate_random_walk, config.sample_rate_hz, m),
          1.0, 6 * k.std_error / k.value)
          << "tau " << p.tau;
    }
  }
}

}  // namespace
