// The IEEE 952/1293 noise fit: exact recovery from model curves, recovery
// within its standard errors from simulated records whose terms are known in
// closed form, and the fit's AVAR per term against those closed forms.
//
// Closed forms (derived, not produced by the code under test), for a rate
// series sampled at fs, tau = m / fs, overlapping AVAR:
//  - white rate noise of std sigma: AVAR = sigma^2 / m = N^2 / tau, N = sigma / sqrt(fs);
//  - y_k = (x_{k+1} - x_k) fs with x white of std Q (white phase, what angle
//    quantization is): the second difference of x has variance 6 Q^2, so
//    AVAR = 6 Q^2 / (2 tau^2) = 3 Q^2 / tau^2;
//  - random walk of the rate with step s: AVAR = s^2 (2 m^2 + 1) / (6 m)
//    = K^2 tau / 3 + s^2 / (6 m), K = s sqrt(fs);
//  - a ramp R t: the second difference of its integral is R tau^2, so
//    AVAR = R^2 tau^2 / 2 exactly.
#include "noise_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "allan_curve.hpp"
#include "allan_summary.hpp"
#include "test_noise.hpp"

namespace {

using allan::NoiseTerm;

// A curve whose ADEV is exactly the model at octave taus, with the EDF and
// chi-squared interval a record of n samples would have.
allan::Curve model_curve(double q, double n_coef, double b, double k, double r, double fs,
                         std::size_t n) {
  allan::Curve c;
  c.n = n;
  c.sample_rate_hz = fs;
  for (std::size_t m = 1; m <= n / 2; m *= 2) {
    allan::CurvePoint p;
    p.m = m;
    p.tau = static_cast<double>(m) / fs;
    p.terms = n + 1 - 2 * m;
    const double avar = 3 * q * q / (p.tau * p.tau) + n_coef * n_coef / p.tau +
                        2 * std::numbers::ln2 / std::numbers::pi * b * b + k * k * p.tau / 3 +
                        r * r * p.tau * p.tau / 2;
    p.adev = std::sqrt(avar);
    p.edf = allan::edf_simple(n + 1, m, allan::NoiseType::kWhiteFm);
    const auto ci = allan::chi2_interval(p.adev, p.edf, allan::kOneSigmaConfidence);
    p.adev_lo = ci.lo;
    p.adev_hi = ci.hi;
    c.points.push_back(p);
  }
  return c;
}

double value(const allan::NoiseFit& f, NoiseTerm t) { return f.term(t).value; }

TEST(NoiseFit, RecoversEveryTermOfAnExactModelCurve) {
  // Crossings near 0.1 s (Q|N), 900 s (N|B), 3300 s (B|K) and 1e5 s (K|R).
  const double q = 2e-4, n = 1e-3, b = 5e-5, k = 1e-6, r = 2.6e-9;
  const auto c = model_curve(q, n, b, k, r, 100.0, std::size_t{1} << 26);
  allan::FitOptions o;
  o.model_error = 0.0;
  o.enabled.fill(true);
  const auto fit = allan::fit_noise_model(c, o);
  EXPECT_NEAR(value(fit, NoiseTerm::kQuantization), q, 1e-6 * q);
  EXPECT_NEAR(value(fit, NoiseTerm::kWhite), n, 1e-6 * n);
  EXPECT_NEAR(value(fit, NoiseTerm::kBiasInstability), b, 1e-6 * b);
  EXPECT_NEAR(value(fit, NoiseTerm::kRateRandomWalk), k, 1e-6 * k);
  EXPECT_NEAR(value(fit, NoiseTerm::kRateRamp), r, 1e-6 * r);
  EXPECT_LT(fit.chi2, 1e-12);
  for (NoiseTerm t : allan::kNoiseTerms) EXPECT_TRUE(fit.term(t).resolved) << allan::term_key(t);
  // Each term dominates one contiguous tau range, in the order of its slope.
  double last = 0.0;
  for (NoiseTerm t : allan::kNoiseTerms) {
    const auto& term = fit.term(t);
    ASSERT_GT(term.dominant_points, 0u) << allan::term_key(t);
    EXPECT_GT(term.dominant_tau_first, last) << allan::term_key(t);
    last = term.dominant_tau_last;
  }
}

TEST(NoiseFit, TermsAbsentFromTheCurveStayAtZeroWithAnUpperBound) {
  const double n = 1e-3, k = 2e-6;
  const auto c = model_curve(0, n, 0, k, 0, 100.0, std::size_t{1} << 22);
  allan::FitOptions o;
  o.enabled.fill(true);
  const auto fit = allan::fit_noise_model(c, o);
  EXPECT_NEAR(value(fit, NoiseTerm::kWhite), n, 1e-6 * n);
  EXPECT_NEAR(value(fit, NoiseTerm::kRateRandomWalk), k, 1e-6 * k);
  for (NoiseTerm t :
       {NoiseTerm::kQuantization, NoiseTerm::kBiasInstability, NoiseTerm::kRateRamp}) {
    const auto& term = fit.term(t);
    EXPECT_FALSE(term.resolved) << allan::term_key(t);
    EXPECT_EQ(term.value, 0.0);
    // The bound is the term alone reaching the upper confidence end somewhere.
    double bound = INFINITY;
    for (const auto& p : c.points) {
      bound = std::min(bound, p.adev_hi / std::sqrt(allan::term_basis(t, p.tau)));
    }
    EXPECT_DOUBLE_EQ(term.upper_bound, bound) << allan::term_key(t);
  }
}

TEST(NoiseFit, DisabledTermsAreLeftOutAndNoTermIsRefused) {
  const auto c = model_curve(0, 1e-3, 5e-5, 0, 0, 100.0, 1 << 20);
  allan::FitOptions o;
  o.enabled = {false, true, false, false, false};
  const auto fit = allan::fit_noise_model(c, o);
  EXPECT_FALSE(fit.term(NoiseTerm::kBiasInstability).resolved);
  EXPECT_TRUE(fit.term(NoiseTerm::kWhite).resolved);
  EXPECT_GT(fit.reduced_chi2, 1.0);  // a floor the model may not use
  EXPECT_TRUE(fit.errors_scaled);
  o.enabled.fill(false);
  EXPECT_THROW(allan::fit_noise_model(c, o), std::invalid_argument);
}

TEST(NoiseFit, AFlatCurveOfZerosResolvesNothing) {
  const std::vector<double> y(1000, -9.81);
  const auto c = allan::compute_curve(std::span<const double>(y), 100.0, {});
  const auto fit = allan::fit_noise_model(c);
  EXPECT_EQ(fit.points, 0u);
  for (NoiseTerm t : allan::kNoiseTerms) EXPECT_FALSE(fit.term(t).resolved);
}

// A simulated record with known Q, N, K and R; the default fit must find
// each within 3 of its standard errors. (Over 60 such records of 2^19
// samples the z-scores of Q, N, K, R had standard deviations 0.13, 0.47,
// 0.70, 0.78: the errors are on the safe side; docs/allan.md.)
struct Simulated {
  double fs = 100.0;
  double q = 4e-4;    // white phase: dominates below ~0.5 s
  double n = 1e-3;    // white rate, unit/sqrt(Hz)
  double k = 1.7e-5;  // rate random walk: crosses N near 100 s
  double r = 5.7e-7;  // ramp: crosses K near 600 s
  std::vector<double> y;

  explicit Simulated(std::size_t samples, std::uint64_t seed) {
    const auto phase = allan_test::white(samples + 1, q, seed);
    const auto white = allan_test::white(samples, n * std::sqrt(fs), seed + 1, -9.80665);
    const auto walk = allan_test::random_walk(samples, k / std::sqrt(fs), seed + 2);
    y.resize(samples);
    for (std::size_t i = 0; i < samples; ++i) {
      y[i] = (phase[i + 1] - phase[i]) * fs + white[i] + walk[i] + r * static_cast<double>(i) / fs;
    }
  }
};

TEST(NoiseFit, RecoversQNKRFromASimulatedRecordWithinThreeStandardErrors) {
  const Simulated sim(std::size_t{1} << 21, 1234);
  const auto c = allan::compute_curve(std::span<const double>(sim.y), sim.fs, {});
  allan::FitOptions o;  // the default weights, and the ramp asked for
  o.enabled.fill(true);
  const auto fit = allan::fit_noise_model(c, o);
  const std::pair<NoiseTerm, double> truth[] = {{NoiseTerm::kQuantization, sim.q},
                                                {NoiseTerm::kWhite, sim.n},
                                                {NoiseTerm::kRateRandomWalk, sim.k},
                                                {NoiseTerm::kRateRamp, sim.r}};
  for (const auto& [t, expected] : truth) {
    const auto& term = fit.term(t);
    ASSERT_TRUE(term.resolved) << allan::term_key(t);
    EXPECT_GT(term.std_error, 0.0);
    EXPECT_NEAR(term.value, expected, 3.0 * term.std_error)
        << allan::term_key(t) << " +- " << term.std_error;
    // A standard error that says nothing would pass the line above.
    EXPECT_LT(term.std_error, 0.3 * expected) << allan::term_key(t);
  }
  // The model's AVAR per term against the closed form of what was simulated,
  // over the taus where that term dominates (2 sigma of the coefficient squared).
  for (const auto& [t, expected] : truth) {
    const auto& term = fit.term(t);
    const double rel = 3.0 * 2.0 * term.std_error / term.value;
    for (const auto& p : c.points) {
      if (p.tau < term.dominant_tau_first || p.tau > term.dominant_tau_last) continue;
      double closed = 0.0;
      switch (t) {
        case NoiseTerm::kQuantization:
          closed = 3 * sim.q * sim.q / (p.tau * p.tau);
          break;
        case NoiseTerm::kWhite:
          closed = sim.n * sim.n / p.tau;
          break;
        case NoiseTerm::kRateRandomWalk:
          // The s^2 / (6 m) part of the discrete walk is white rate noise,
          // which the N term takes.
          closed = sim.k * sim.k * p.tau / 3;
          break;
        case NoiseTerm::kRateRamp:
          closed = sim.r * sim.r * p.tau * p.tau / 2;
          break;
        default:
          break;
      }
      EXPECT_NEAR(fit.term_avar(t, p.tau) / closed, 1.0, rel)
          << allan::term_key(t) << " at tau " << p.tau;
    }
  }
}

TEST(NoiseFit, ReadOutsOfASimulatedRecordMatchTheClosedForms) {
  // White + random walk, crossing at sqrt(3) N / K = 173 s: at 1 s the -1/2
  // line is N (the walk adds 3e-5 of the variance there) and the +1/2 line
  // over the long taus, extrapolated to 3 s, is K.
  const double fs = 100.0, n = 1e-3, k = 1e-5;
  const std::size_t samples = std::size_t{1} << 21;
  const auto white = allan_test::white(samples, n * std::sqrt(fs), 99);
  const auto walk = allan_test::random_walk(samples, k / std::sqrt(fs), 100);
  std::vector<double> y(samples);
  for (std::size_t i = 0; i < samples; ++i) y[i] = white[i] + walk[i];
  const auto c = allan::compute_curve(std::span<const double>(y), fs, {});
  const auto summary = allan::summarize(c);
  // Relative standard deviation of a line read through points with these
  // EDFs: Var(log adev) = 1 / (2 EDF) per point, averaged.
  auto line_rel_sd = [&](const allan::SlopeLine& line) {
    double edf = 0.0;
    for (const auto& p : c.points) {
      if (p.tau >= line.tau_first && p.tau <= line.tau_last) edf += p.edf;
    }
    return 1.0 / std::sqrt(2.0 * edf);
  };
  ASSERT_TRUE(summary.velocity_random_walk.found);
  ASSERT_TRUE(summary.rate_random_walk.found);
  EXPECT_NEAR(summary.velocity_random_walk.value / n, 1.0,
              3 * line_rel_sd(summary.velocity_random_walk) + 1e-4);
  EXPECT_NEAR(summary.rate_random_walk.value / k, 1.0, 3 * line_rel_sd(summary.rate_random_walk));
  const auto fit = allan::fit_noise_model(c);
  EXPECT_NEAR(value(fit, NoiseTerm::kWhite), n, 3 * fit.term(NoiseTerm::kWhite).std_error);
  EXPECT_NEAR(value(fit, NoiseTerm::kRateRandomWalk), k,
              3 * fit.term(NoiseTerm::kRateRandomWalk).std_error);
}

}  // namespace
