// The closed forms of sim_avar.hpp against independent computations (the
// autocovariance double sum, the continuous-time formula, the IEEE flicker
// floor), and simulated records against the closed forms. Statistical
// tolerances are 5 standard errors of the overlapping Allan variance,
// sqrt(2 / edf) with the equivalent degrees of freedom of NIST SP 1065
// Table 5, so a correct simulator fails with probability < 1e-5 per check
// for the fixed seeds used here.
#include "sim_avar.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "mems_sim.hpp"

namespace {

using mems_sim::GaussMarkov;
using mems_sim::SimConfig;
using mems_sim::Simulator;

std::vector<double> run(const SimConfig& c) {
  Simulator sim(c);
  std::vector<double> out(c.samples * c.total_channels());
  sim.generate(out, c.samples);
  return out;
}

// Overlapping Allan variance (NIST SP 1065 eq. 11) of channel `ch` of an
// interleaved record: second differences of the integrated series, O(N) per m.
double overlapping_avar(const std::vector<double>& v, std::size_t nch, std::size_t ch,
                        std::size_t m) {
  const std::size_t n = v.size() / nch;
  double mean = 0;
  for (std::size_t i = 0; i < n; ++i) mean += v[i * nch + ch];
  mean /= static_cast<double>(n);
  // Removing the mean only subtracts a line from x, which the second
  // differences cancel; it keeps the integrated series small.
  std::vector<double> x(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) x[i + 1] = x[i] + (v[i * nch + ch] - mean);
  double s = 0;
  for (std::size_t i = 0; i + 2 * m <= n; ++i) {
    const double d = x[i + 2 * m] - 2 * x[i + m] + x[i];
    s += d * d;
  }
  const double md = static_cast<double>(m);
  return s / (2 * md * md * static_cast<double>(n - 2 * m + 1));
}

// Equivalent degrees of freedom of the overlapping AVAR, NIST SP 1065 Table 5
// (flicker FM at m = 1 with (N - 2)^2: an edf must grow with N).
double edf_white_fm(double n, double m) {
  return (3 * (n - 1) / (2 * m) - 2 * (n - 2) / n) * 4 * m * m / (4 * m * m + 5);
}
double edf_flicker_fm(double n, double m) {
  return m == 1 ? 2 * (n - 2) * (n - 2) / (2.3 * n - 4.9) : 5 * n * n / (4 * m * (n + 3 * m));
}
double edf_random_walk_fm(double n, double m) {
  return (n - 2) / m * ((n - 1) * (n - 1) - 3 * m * (n - 1) + 4 * m * m) / ((n - 3) * (n - 3));
}
double tolerance(double edf) { return 5 * std::sqrt(2 / edf); }

// The exact AVAR from the autocovariance sigma^2 phi^|h|: Var(S2 - S1) / (2 m^2)
// for the sums S1, S2 of two adjacent clusters, as a weighted sum over lags
// (weight 2m - 3h for h <= m, -(2m - h) beyond), in long double.
long double autocovariance_avar(double phi, double sigma, std::size_t m) {
  const long double mm = static_cast<long double>(m);
  long double sum = 2 * mm;  // lag 0
  long double power = 1;
  for (std::size_t h = 1; h < 2 * m; ++h) {
    power *= phi;
    const long double hh = static_cast<long double>(h);
    sum += 2 * (h <= m ? 2 * mm - 3 * hh : -(2 * mm - hh)) * power;
  }
  return static_cast<long double>(sigma) * sigma * sum / (2 * mm * mm);
}

TEST(MemsSimAvar, SimpleTermsHaveTheirTextbookForms) {
  const double fs = 200, n = 0.003, k = 2e-4, r = 1e-5, q = 0.01;
  for (std::uint64_t m : {1u, 7u, 200u, 5000u}) {
    const double tau = static_cast<double>(m) / fs, md = static_cast<double>(m);
    EXPECT_DOUBLE_EQ(mems_sim::white_avar(n, fs, m), n * n / tau);
    EXPECT_DOUBLE_EQ(mems_sim::rate_random_walk_avar(k, fs, m),
                     k * k / fs * (2 * md * md + 1) / (6 * md));
    EXPECT_DOUBLE_EQ(mems_sim::rate_ramp_avar(r, fs, m), r * r * tau * tau / 2);
    EXPECT_DOUBLE_EQ(mems_sim::quantization_avar(q, m), q * q / 12 / md);
  }
  // The walk tends to K^2 tau / 3.
  EXPECT_NEAR(mems_sim::rate_random_walk_avar(k, fs, 100000) / (k * k * 500 / 3), 1, 1e-9);
  EXPECT_DOUBLE_EQ(std::sqrt(mems_sim::flicker_floor_avar(1.0)),
                   std::sqrt(2 * std::log(2.0) / std::numbers::pi));
  EXPECT_NEAR(std::sqrt(mems_sim::flicker_floor_avar(1.0)), 0.664, 5e-4);
  EXPECT_THROW(mems_sim::white_avar(n, fs, 0), std::invalid_argument);
}

TEST(MemsSimAvar, DiscreteGaussMarkovMatchesTheAutocovarianceSum) {
  for (double phi : {-0.9, -0.3, 0.0, 1e-9, 0.3, 0.9, 0.999, 0.99999}) {
    for (std::size_t m : {1u, 2u, 3u, 7u, 50u, 333u, 2000u}) {
      const long double want = autocovariance_avar(phi, 0.7, m);
      const double got = mems_sim::gauss_markov_avar({phi, 0.7}, m);
      // The long-double reference loses ~1e-19 / (m (1 - phi))^2 near phi = 1.
      EXPECT_NEAR(got / static_cast<double>(want), 1.0, 1e-11) << "phi " << phi << " m " << m;
    }
  }
  EXPECT_EQ(mems_sim::gauss_markov_avar({0.5, 0.0}, 10), 0.0);
  // m = 1: half the mean square of one step, sigma^2 (1 - phi) (1 - phi is exact here).
  EXPECT_NEAR(mems_sim::gauss_markov_avar({0.999999, 1.0}, 1), 1.0 - 0.999999, 1e-20);
}

TEST(MemsSimAvar, DiscreteGaussMarkovTendsToTheContinuousForm) {
  const double fs = 1000, T = 10;  // fs T = 1e4
  const GaussMarkov gm{mems_sim::phi_from_correlation_time(T, fs), 0.02};
  for (std::uint64_t m : {100u, 1000u, 10000u, 18930u, 100000u, 1000000u}) {
    const double tau = static_cast<double>(m) / fs;
    // Sampling adds sigma^2 lambda / (3m) and O(lambda) relative terms, lambda = 1/(fs T).
    EXPECT_NEAR(
        mems_sim::gauss_markov_avar(gm, m) / mems_sim::gauss_markov_avar_continuous(0.02, T, tau),
        1.0, 2e-4)
        << "tau " << tau;
  }
  // The peak quoted in docs/noise_model.md: ADEV 0.6174 sigma at tau = 1.893 T.
  double best = 0, best_x = 0;
  for (double x = 1.5; x < 2.3; x += 1e-4) {
    const double adev = std::sqrt(mems_sim::gauss_markov_avar_continuous(1.0, 1.0, x));
    if (adev > best) best = adev, best_x = x;
  }
  EXPECT_NEAR(best, 0.6174, 1e-4);
  EXPECT_NEAR(best_x, 1.893, 1e-3);
  // Far above T: white with 2 sigma^2 T / tau; far below: 2 sigma^2 tau / (3T).
  EXPECT_NEAR(mems_sim::gauss_markov_avar_continuous(1.0, 1.0, 1e6) / 2e-6, 1.0, 1e-5);
  EXPECT_NEAR(mems_sim::gauss_markov_avar_continuous(1.0, 1.0, 1e-4) / (2e-4 / 3), 1.0, 1e-4);
}

TEST(MemsSimAvar, BankTermsAreLogSpacedWithEqualSigmas) {
  const mems_sim::CorrelationBand band{0.1, 1000};
  const auto bank = mems_sim::bias_instability_bank(2e-3, band, 100);
  // 2 per octave over log2(1e4) = 13.3 octaves: ceil(26.6) + 1 terms.
  ASSERT_EQ(bank.size(), 28u);
  const double log_step = std::log(1e4) / 27;
  for (std::size_t i = 0; i < bank.size(); ++i) {
    const double T = 0.1 * std::exp(static_cast<double>(i) * log_step);
    EXPECT_NEAR(bank[i].phi, std::exp(-1 / (100 * T)), 1e-15) << i;
    EXPECT_NEAR(bank[i].sigma, 2e-3 * std::sqrt(log_step / std::numbers::pi), 1e-16) << i;
  }
  EXPECT_TRUE(mems_sim::bias_instability_bank(0.0, band, 100).empty());
  // A narrow band still has two terms; a very wide one is capped.
  EXPECT_EQ(mems_sim::bias_instability_bank(1, {1, 1.01}, 100).size(), 2u);
  EXPECT_EQ(mems_sim::bias_instability_bank(1, {1e-3, 1e12}, 100).size(), mems_sim::kMaxBankTerms);
}

// The deviations from the flicker floor documented in docs/noise_model.md:
// the bank's edges pull its Allan variance below the floor by ~1.2 T_lo / tau
// at the short end and ~0.4 tau / T_hi at the long end, the same for every
// band of at least three decades, and never push it above.
TEST(MemsSimAvar, BankAllanVarianceIsTheFlickerFloorInsideTheBand) {
  for (const mems_sim::CorrelationBand band :
       {mems_sim::CorrelationBand{0.1, 1000}, {0.01, 1e4}, {1e-3, 1e6}}) {
    const double fs = 100 / band.shortest_s;  // fs T >= 100: sampling is negligible
    const double floor = mems_sim::flicker_floor_avar(3e-4);
    double worst_30 = 0, worst_10 = 0, highest = 0;
    for (double tau = band.shortest_s * 10; tau <= band.longest_s / 10 * 1.0001;
         tau *= std::pow(2.0, 0.125)) {
      const auto m = static_cast<std::uint64_t>(std::llround(tau * fs));
      const double ratio = mems_sim::bias_instability_bank_avar(3e-4, band, fs, m) / floor;
      highest = std::max(highest, ratio);
      worst_10 = std::max(worst_10, std::abs(ratio - 1));
      if (tau >= band.shortest_s * 30 * 0.9999 && tau <= band.longest_s / 30 * 1.0001) {
        worst_30 = std::max(worst_30, std::abs(ratio - 1));
      }
    }
    EXPECT_LT(worst_30, 0.042) << band.shortest_s;  // tau in [30 T_lo, T_hi / 30]
    EXPECT_LT(worst_10, 0.115) << band.shortest_s;  // tau in [10 T_lo, T_hi / 10]
    EXPECT_LT(highest, 1.0) << band.shortest_s;
  }
  // The deviation is the band's edges, not the spacing. The n terms stand for
  // the spectrum of ln T in [ln T_lo - step/2, ln T_hi + step/2] (a midpoint
  // rule); 2n terms at half the spacing over that same range (sigma^2 halved,
  // as sigma^2 = B^2 ln(r) / pi) give the same Allan variance to < 1e-3, the
  // midpoint rule's O(step^2) error at the two ends. The spacing ripple
  // itself is 2 sech(pi^2 / ln r) of the spectrum (Poisson summation), ~1e-12
  // for two terms per octave.
  const mems_sim::CorrelationBand band{0.1, 1000};
  const double fs = 1000;
  const auto bank = mems_sim::bias_instability_bank(1, band, fs);
  const double log_step = std::log(1e4) / static_cast<double>(bank.size() - 1);
  std::vector<GaussMarkov> dense;
  for (std::size_t i = 0; i < 2 * bank.size(); ++i) {
    const double T = 0.1 * std::exp((static_cast<double>(i) / 2 - 0.25) * log_step);
    dense.push_back(
        {mems_sim::phi_from_correlation_time(T, fs), std::sqrt(log_step / 2 / std::numbers::pi)});
  }
  for (std::uint64_t m : {300u, 1000u, 3000u, 10000u, 30000u, 100000u, 300000u}) {
    double sum = 0;
    for (const auto& t : dense) sum += mems_sim::gauss_markov_avar(t, m);
    EXPECT_NEAR(mems_sim::bias_instability_bank_avar(1, band, fs, m) / sum, 1.0, 1e-3) << "m " << m;
  }
  const double at_center = mems_sim::bias_instability_bank_avar(1, band, fs, 10000);
  EXPECT_NEAR(at_center / mems_sim::flicker_floor_avar(1), 0.984, 1e-3);
}

TEST(MemsSimAvar, SimulatedGaussMarkovAndBankFollowTheirClosedForms) {
  SimConfig c;
  c.samples = 1000000;
  c.sample_rate_hz = 100;
  c.bias = 0.3;
  c.bias_instability_coefficient = 1e-3;
  c.bias_instability_band = {0.05, 5};  // 15 terms
  const auto v = run(c);
  const double n = static_cast<double>(c.samples);
  for (std::size_t m : {1u, 10u, 50u, 200u}) {
    const double want = mems_sim::bias_instability_bank_avar(1e-3, c.bias_instability_band, 100, m);
    // Inside the band the bank is flicker FM; at m = 1 it is nearly white.
    const double edf = std::min(edf_flicker_fm(n, static_cast<double>(m)),
                                edf_white_fm(n, static_cast<double>(m)));
    EXPECT_NEAR(overlapping_avar(v, 1, 0, m) / want, 1.0, tolerance(edf)) << "m " << m;
  }
  // One Gauss-Markov term near its Allan peak and on both slopes.
  SimConfig g;
  g.samples = 400000;
  g.bias_instability = {{mems_sim::phi_from_correlation_time(0.5, 100), 0.01}};
  const auto w = run(g);
  for (std::size_t m : {5u, 95u, 1000u}) {
    const double want = mems_sim::gauss_markov_avar(g.bias_instability[0], m);
    // Below T the term walks, above it is white: the walk's edf is the smaller.
    const double edf = edf_random_walk_fm(4e5, static_cast<double>(m));
    EXPECT_NEAR(overlapping_avar(w, 1, 0, m) / want, 1.0, tolerance(edf)) << "m " << m;
  }
}

TEST(MemsSimAvar, RampAllanVarianceIsExact) {
  SimConfig c;
  c.samples = 100000;
  c.sample_rate_hz = 50;
  c.bias = 2.0;
  c.rate_ramp = 3e-3;
  const auto v = run(c);
  for (std::size_t m : {1u, 10u, 1000u, 20000u}) {
    EXPECT_NEAR(overlapping_avar(v, 1, 0, m) / mems_sim::rate_ramp_avar(3e-3, 50, m), 1.0, 1e-6)
        << "m " << m;
  }
}

TEST(MemsSimAvar, GyroChannelsFollowTheirOwnModel) {
  SimConfig c;
  c.samples = 300000;
  c.sample_rate_hz = 100;
  c.channels = 3;
  c.bias = -9.80665;
  c.white_density = 1e-3;
  c.gyro_channels = 3;
  c.gyro.bias = 0.01;
  c.gyro.white_density = 5e-4;                 // AVAR 2.5e-7 / tau
  c.gyro.bias_instability_coefficient = 3e-4;  // floor 4e-8
  c.gyro.bias_instability_band = {0.5, 500};
  c.gyro.rate_random_walk = 2e-5;   // 1.3e-10 tau
  c.gyro.rate_ramp = 2e-6;          // 2e-12 tau^2
  c.gyro.quantization_step = 5e-4;  // per-sample white std 5e-3 = 10 steps
  const auto v = run(c);
  const double n = static_cast<double>(c.samples);
  for (std::size_t m : {1u, 10u, 100u, 1000u}) {
    const double md = static_cast<double>(m);
    const double want = mems_sim::channel_avar(c.gyro, 100, m);
    // Three independent channels: their mean has three times the edf.
    double got = 0;
    for (std::size_t j = 0; j < 3; ++j) got += overlapping_avar(v, 6, 3 + j, m) / 3;
    const double edf =
        3 * std::min({edf_white_fm(n, md), edf_flicker_fm(n, md), edf_random_walk_fm(n, md)});
    EXPECT_NEAR(got / want, 1.0, tolerance(edf)) << "m " << m;
    // The accelerometer channels keep their own (white) model.
    const double accel = overlapping_avar(v, 6, 0, m);
    EXPECT_NEAR(accel / mems_sim::channel_avar(c, 100, m), 1.0, tolerance(edf_white_fm(n, md)))
        << "m " << m;
  }
}

}  // namespace
