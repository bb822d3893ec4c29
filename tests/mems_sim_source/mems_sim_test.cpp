// Determinism and exactness of the simulator: values against an independent
// pure-Python reimplementation (reference_stream.py), batch independence,
// term independence, the pendulum formula, quantization, bad input.
#include "mems_sim.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "reference_values.inc"

namespace {

using mems_sim::SimConfig;
using mems_sim::Simulator;

std::vector<double> run(const SimConfig& c, std::size_t chunk = 1000) {
  Simulator sim(c);
  std::vector<double> out(c.samples * c.channels);
  std::size_t done = 0;
  while (sim.remaining() > 0) {
    done += sim.generate(std::span(out).subspan(done * c.channels), chunk);
  }
  EXPECT_EQ(done, c.samples);
  return out;
}

void expect_close_to_reference(const std::vector<double>& got, const double* want, std::size_t n) {
  ASSERT_EQ(got.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    // Python uses libm's log, we use portable_log: they may differ by an ulp.
    EXPECT_NEAR(got[i], want[i], 1e-13 * std::max(1.0, std::abs(want[i]))) << "value " << i;
  }
}

TEST(MemsSim, StandardMt19937_64IsTheEngineTheReferenceAssumes) {
  std::mt19937_64 engine;  // default seed 5489
  engine.discard(9999);
  EXPECT_EQ(engine(), kMt64TenThousandth);
}

TEST(MemsSim, WhiteNoiseMatchesIndependentPythonImplementation) {
  SimConfig c;
  c.samples = 6;
  c.seed = 42;
  c.bias = -9.80665;
  c.white_density = 0.004;
  expect_close_to_reference(run(c), kWhiteOnly, std::size(kWhiteOnly));
}

TEST(MemsSim, AllTermsTwoChannelsMatchIndependentPythonImplementation) {
  SimConfig c;
  c.samples = 5;
  c.seed = 7;
  c.channels = 2;
  c.bias = 1.5;
  c.white_density = 0.002;
  c.ar_drift = {0.5, 0.01};
  c.bias_instability = {{mems_sim::phi_from_correlation_time(2.0, 100.0), 0.003},
                        {mems_sim::phi_from_correlation_time(20.0, 100.0), 0.001}};
  c.rate_random_walk = 0.0005;
  expect_close_to_reference(run(c), kAllTerms, std::size(kAllTerms));
}

TEST(MemsSim, QuantizedOutputMatchesIndependentPythonImplementation) {
  SimConfig c;
  c.samples = 5;
  c.seed = 3;
  c.white_density = 0.01;
  c.ar_drift = {0.9, 0.05};
  c.quantization_step = 0.01;
  expect_close_to_reference(run(c), kQuantized, std::size(kQuantized));
}

TEST(MemsSim, SameSeedSameSamplesWhateverTheBatchSize) {
  SimConfig c;
  c.samples = 3001;
  c.channels = 3;
  c.seed = 99;
  c.white_density = 0.003;
  c.ar_drift = {0.7, 0.02};
  c.bias_instability = {{0.999, 0.001}};
  c.rate_random_walk = 1e-4;
  const auto whole = run(c, 100000);
  EXPECT_EQ(run(c, 1), whole);  // bit-identical, not just close
  EXPECT_EQ(run(c, 7), whole);
  EXPECT_EQ(run(c, 1000), whole);
  c.seed = 100;
  const auto other = run(c, 1000);
  std::size_t equal = 0;
  for (std::size_t i = 0; i < whole.size(); ++i) equal += (whole[i] == other[i]);
  EXPECT_EQ(equal, 0u);
}

// A checkpoint in the middle of a record, at an odd sample so that the
// polar method holds a spare value: a fresh simulator restored from it
// generates bit for bit the rest of the uninterrupted record.
TEST(MemsSim, RestoredStateGoesOnWithTheSameSamples) {
  SimConfig c;
  c.samples = 2001;
  c.channels = 2;
  c.gyro_channels = 1;
  c.seed = 5;
  c.white_density = 0.003;
  c.ar_drift = {0.7, 0.02};
  c.bias_instability = {{0.999, 0.001}};
  c.bias_instability_coefficient = 0.0004;
  c.rate_random_walk = 1e-4;
  c.gyro.white_density = 0.001;
  c.gyro.rate_random_walk = 2e-5;
  const std::size_t nch = c.total_channels();
  std::vector<double> whole(c.samples * nch);
  Simulator(c).generate(whole, c.samples);

  Simulator first(c);
  std::vector<double> resumed(c.samples * nch);
  first.generate(resumed, 777);
  const std::string state = first.save_state();
  Simulator second(c);
  second.restore_state(state);
  EXPECT_EQ(second.produced(), 777u);
  EXPECT_EQ(second.save_state(), state);
  second.generate(std::span(resumed).subspan(777 * nch), c.samples);
  EXPECT_EQ(resumed, whole);  // bit-identical

  SimConfig fewer = c;
  fewer.channels = 1;
  Simulator other(fewer);
  EXPECT_THROW(other.restore_state(state), std::runtime_error);
  EXPECT_THROW(Simulator(c).restore_state(state.substr(0, state.size() / 2)), std::runtime_error);
  EXPECT_THROW(Simulator(c).restore_state(state + " 1"), std::runtime_error);
}

TEST(MemsSim, ChannelsAreIndependentRealizations) {
  SimConfig c;
  c.samples = 20000;
  c.channels = 2;
  c.white_density = 0.01;
  const auto v = run(c);
  double s01 = 0, s00 = 0, s11 = 0;
  for (std::size_t i = 0; i < c.samples; ++i) {
    s01 += v[2 * i] * v[2 * i + 1];
    s00 += v[2 * i] * v[2 * i];
    s11 += v[2 * i + 1] * v[2 * i + 1];
  }
  // Correlation of independent series: standard error 1/sqrt(n) = 0.0071.
  EXPECT_LT(std::abs(s01 / std::sqrt(s00 * s11)), 4.5 / std::sqrt(20000.0));
}

TEST(MemsSim, SwitchingATermOnLeavesTheOtherTermsUnchanged) {
  SimConfig white;
  white.samples = 500;
  white.white_density = 0.004;
  SimConfig rrw_only;
  rrw_only.samples = 500;
  rrw_only.rate_random_walk = 0.001;
  SimConfig both = white;
  both.rate_random_walk = 0.001;
  const auto w = run(white), r = run(rrw_only), b = run(both);
  for (std::size_t i = 0; i < w.size(); ++i) EXPECT_NEAR(b[i], w[i] + r[i], 1e-15);
}

TEST(MemsSim, PendulumFollowsItsFormula) {
  SimConfig c;
  c.samples = 300;
  c.sample_rate_hz = 50;
  c.bias = 0.25;
  c.pendulum = {2.0, 0.3, 2 * std::numbers::pi * 0.8, 0.4};
  const auto v = run(c, 64);
  for (std::size_t k = 0; k < c.samples; ++k) {
    const double t = static_cast<double>(k) / 50.0;
    EXPECT_NEAR(v[k],
                0.25 + 2.0 * std::exp(-0.3 * t) * std::cos(2 * std::numbers::pi * 0.8 * t + 0.4),
                1e-14);
  }
}

TEST(MemsSim, QuantizationRoundsToTheStepAndAddsStepSquaredOverTwelve) {
  SimConfig c;
  c.samples = 200000;
  c.white_density = 0.01;  // per-sample std 0.1 = 10 steps: rounding error ~ uniform
  c.quantization_step = 0.01;
  const auto q = run(c);
  c.quantization_step = 0;
  const auto x = run(c);
  double var_err = 0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const double steps = q[i] / 0.01;
    EXPECT_NEAR(steps, std::round(steps), 1e-9) << i;
    var_err += (q[i] - x[i]) * (q[i] - x[i]);
  }
  var_err /= static_cast<double>(q.size());
  // Uniform(-d/2, d/2): variance d^2/12; relative standard error of the
  // sample variance sqrt(0.8 / n) = 0.002 (kurtosis 1.8).
  EXPECT_NEAR(var_err / (1e-4 / 12.0), 1.0, 0.01);
}

TEST(MemsSim, CorrelationTimeGivesPhiExp) {
  EXPECT_NEAR(mems_sim::phi_from_correlation_time(2.0, 100.0), std::exp(-1.0 / 200.0), 2e-16);
  EXPECT_NEAR(mems_sim::phi_from_correlation_time(0.003, 100.0), std::exp(-1.0 / 0.3), 1e-16);
  EXPECT_THROW(mems_sim::phi_from_correlation_time(0.0, 100.0), std::invalid_argument);
}

TEST(MemsSim, PortableLogAndExpAgreeWithLibm) {
  for (double x : {1e-300, 1e-20, 0.001, 0.3, 0.7071, 1.0, 1.0000001, 2.5, 1e10, 1e300}) {
    EXPECT_NEAR(mems_sim::portable_log(x), std::log(x),
                4e-16 * std::max(1.0, std::abs(std::log(x))))
        << x;
  }
  for (double x : {-700.0, -20.0, -1.0, -0.005, 0.0, 0.3, 1.0, 50.0, 700.0}) {
    EXPECT_NEAR(mems_sim::portable_exp(x) / std::exp(x), 1.0, 4e-16) << x;
  }
}

TEST(MemsSim, BadConfigurationNamesTheField) {
  auto message = [](SimConfig c) -> std::string {
    try {
      Simulator s(c);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "no error";
  };
  SimConfig c;
  c.channels = 0;
  EXPECT_NE(message(c).find("channels"), std::string::npos) << message(c);
  c = {};
  c.sample_rate_hz = -1;
  EXPECT_NE(message(c).find("sample_rate_hz"), std::string::npos) << message(c);
  c = {};
  c.ar_drift = {1.0, 0.1};
  EXPECT_NE(message(c).find("phi"), std::string::npos) << message(c);
  c = {};
  c.bias_instability = {{0.5, -1.0}};
  EXPECT_NE(message(c).find("bias-instability term 1"), std::string::npos) << message(c);
  c = {};
  c.white_density = std::nan("");
  EXPECT_NE(message(c).find("white_density"), std::string::npos) << message(c);

  c = {};
  c.samples = 10;
  Simulator sim(c);
  std::vector<double> small(5);
  EXPECT_THROW(sim.generate(small, 10), std::invalid_argument);
}

}  // namespace
