// The 6-axis additions: gyro channels (seeding, independence from the
// accelerometer channels), the rate ramp's exact values, the bank's seeds,
// per-channel units, and the refusals of bad values.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "mems_sim.hpp"

namespace {

using mems_sim::SimConfig;
using mems_sim::Simulator;

std::vector<double> run(const SimConfig& c, std::size_t chunk = 1000) {
  Simulator sim(c);
  const std::size_t nch = c.total_channels();
  std::vector<double> out(c.samples * nch);
  std::size_t done = 0;
  while (sim.remaining() > 0) done += sim.generate(std::span(out).subspan(done * nch), chunk);
  return out;
}

// Channel `ch` of an interleaved record.
std::vector<double> channel(const std::vector<double>& v, std::size_t nch, std::size_t ch) {
  std::vector<double> out;
  for (std::size_t i = ch; i < v.size(); i += nch) out.push_back(v[i]);
  return out;
}

SimConfig accelerometer() {
  SimConfig c;
  c.samples = 2000;
  c.channels = 3;
  c.seed = 11;
  c.bias = -9.80665;
  c.white_density = 0.003;
  c.ar_drift = {0.4, 0.001};
  c.bias_instability = {{0.99, 0.002}};
  c.bias_instability_coefficient = 1e-3;
  c.rate_random_walk = 1e-4;
  c.rate_ramp = 1e-3;
  c.quantization_step = 1e-4;
  c.pendulum = {0.5, 0.1, 3.0, 0.2};
  return c;
}

mems_sim::ChannelModel gyro_model() {
  mems_sim::ChannelModel g;
  g.bias = 0.002;
  g.white_density = 2e-4;
  g.bias_instability_coefficient = 5e-5;
  g.bias_instability_band = {0.5, 200};
  g.rate_random_walk = 1e-6;
  g.rate_ramp = 1e-7;
  return g;
}

TEST(MemsSimImu, GyroChannelsLeaveTheAccelerometerChannelsUnchanged) {
  const SimConfig accel = accelerometer();
  SimConfig imu = accel;
  imu.gyro_channels = 3;
  imu.gyro = gyro_model();
  const auto a = run(accel), b = run(imu, 77);
  ASSERT_EQ(b.size(), 6 * a.size() / 3);
  for (std::size_t ch = 0; ch < 3; ++ch) EXPECT_EQ(channel(b, 6, ch), channel(a, 3, ch)) << ch;
}

TEST(MemsSimImu, GyroChannelJIsSeededAsChannelsPlusJ) {
  SimConfig imu = accelerometer();
  imu.gyro_channels = 2;
  imu.gyro = gyro_model();
  const auto b = run(imu);
  // The same model as the accelerometer model of a wider record without
  // gyro channels (and without the pendulum, which gyro channels do not see).
  SimConfig wide;
  static_cast<mems_sim::ChannelModel&>(wide) = gyro_model();
  wide.samples = imu.samples;
  wide.seed = imu.seed;
  wide.channels = 5;
  const auto w = run(wide);
  for (std::size_t j = 0; j < 2; ++j) EXPECT_EQ(channel(b, 5, 3 + j), channel(w, 5, 3 + j)) << j;
}

TEST(MemsSimImu, RampAddsExactlyRateTimesSampleTime) {
  SimConfig c;
  c.samples = 5000;
  c.sample_rate_hz = 333;
  c.rate_ramp = -2.5e-3;
  const auto v = run(c, 7);
  for (std::size_t k = 0; k < c.samples; ++k) {
    ASSERT_EQ(v[k], -2.5e-3 * (static_cast<double>(k) / 333.0)) << k;
  }
  // On top of the other terms it only adds (to rounding of the sum).
  SimConfig noisy = accelerometer();
  noisy.rate_ramp = 0;
  noisy.pendulum = {};
  SimConfig ramped = noisy;
  ramped.rate_ramp = 0.01;
  noisy.quantization_step = ramped.quantization_step = 0;
  const auto x = run(noisy), y = run(ramped);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t = static_cast<double>(i / 3) / noisy.sample_rate_hz;
    ASSERT_NEAR(y[i], x[i] + 0.01 * t, 1e-14) << i;
  }
}

TEST(MemsSimImu, BankTermsHaveTheirOwnSeeds) {
  // 32 explicit terms use ids 3..34; the bank starts at 35, so switching the
  // bank on adds a sum independent of everything else.
  SimConfig explicit_terms;
  explicit_terms.samples = 3000;
  explicit_terms.white_density = 1e-3;
  for (std::size_t j = 0; j < mems_sim::kMaxGaussMarkovTerms; ++j) {
    explicit_terms.bias_instability.push_back({0.9, 1e-3});
  }
  SimConfig bank_only;
  bank_only.samples = 3000;
  bank_only.bias_instability_coefficient = 1e-3;
  SimConfig both = explicit_terms;
  both.bias_instability_coefficient = 1e-3;
  const auto e = run(explicit_terms), b = run(bank_only), s = run(both);
  double correlation = 0, norm_e = 0, norm_b = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_NEAR(s[i], e[i] + b[i], 1e-14) << i;
    correlation += (e[i] - 0) * b[i];
    norm_e += e[i] * e[i];
    norm_b += b[i] * b[i];
  }
  // Equal seeds would make the last explicit term and the first bank term
  // equal up to scale; a loose bound is enough to catch that.
  EXPECT_LT(std::abs(correlation) / std::sqrt(norm_e * norm_b), 0.5);
  static_assert(mems_sim::kFirstBankTerm ==
                mems_sim::kFirstGmTerm + mems_sim::kMaxGaussMarkovTerms);
}

TEST(MemsSimImu, StreamUnitIsOnePerChannelWithGyroChannels) {
  SimConfig c;
  c.channels = 3;
  EXPECT_EQ(mems_sim::stream_unit(c, "m/s^2", "rad/s"), "m/s^2");
  // Without gyro channels the unit is passed through as before, commas and all.
  EXPECT_EQ(mems_sim::stream_unit(c, "a,b", "rad/s"), "a,b");
  c.gyro_channels = 3;
  EXPECT_EQ(mems_sim::stream_unit(c, "m/s^2", "rad/s"), "m/s^2,m/s^2,m/s^2,rad/s,rad/s,rad/s");
  c.channels = 1;
  c.gyro_channels = 2;
  EXPECT_EQ(mems_sim::stream_unit(c, "g", "deg/s"), "g,deg/s,deg/s");
  try {
    mems_sim::stream_unit(c, "g", "deg,s");
    ADD_FAILURE() << "a comma in gyro_unit was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gyro_unit"), std::string::npos) << e.what();
  }
  EXPECT_THROW(mems_sim::stream_unit(c, "m,s", "rad/s"), std::invalid_argument);
}

std::string message(const SimConfig& c) {
  try {
    Simulator s(c);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}

TEST(MemsSimImu, BadValuesAreRefusedNamingTheParameter) {
  auto expect_named = [](const SimConfig& c, const std::string& name) {
    const std::string m = message(c);
    EXPECT_NE(m.find(name), std::string::npos) << m;
  };
  SimConfig c;
  c.bias_instability_coefficient = -1e-3;
  expect_named(c, "bias_instability");
  c = {};
  c.bias_instability_band = {10, 10};
  expect_named(c, "bias_instability_band_s");
  c = {};
  c.bias_instability_band = {100, 1};
  expect_named(c, "bias_instability_band_s");
  c = {};
  c.bias_instability_band = {0, 1};
  expect_named(c, "bias_instability_band_s");
  c = {};
  c.bias_instability_band = {1, INFINITY};
  expect_named(c, "bias_instability_band_s");
  c = {};
  c.rate_ramp = NAN;
  expect_named(c, "rate_ramp");
  c = {};
  c.gyro_channels = mems_sim::kMaxGyroChannels + 1;
  expect_named(c, "gyro_channels");
  c = {};
  c.channels = mems_sim::kMaxChannels + 1;
  expect_named(c, "channels");
  c = {};
  c.gyro.bias_instability_coefficient = -1;
  expect_named(c, "gyro_bias_instability");
  c = {};
  c.gyro.bias_instability_band = {5, 1};
  expect_named(c, "gyro_bias_instability_band_s");
  c = {};
  c.gyro.white_density = -1;
  expect_named(c, "gyro_white_density");
  c = {};
  c.gyro.rate_random_walk = -1;
  expect_named(c, "gyro_rate_random_walk");
  c = {};
  c.gyro.quantization_step = -1;
  expect_named(c, "gyro_quantization_step");
  // The accelerometer messages are the ones from before gyro channels existed.
  c = {};
  c.bias_instability = {{0.5, -1.0}};
  expect_named(c, "bias-instability term 1");
  c = {};
  c.gyro_channels = mems_sim::kMaxGyroChannels;
  EXPECT_EQ(message(c), "no error");
}

TEST(MemsSimImu, BatchesAboveTwoToThe26ValuesAreRefused) {
  SimConfig c;
  c.channels = 4096;
  // The known crash: 4096 x 524288 = 2^31 values overflowed an int.
  try {
    mems_sim::validate_batch_size(c, 524288);
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("batch_size"), std::string::npos) << m;
    EXPECT_NE(m.find("channels 4096"), std::string::npos) << m;
    EXPECT_NE(m.find("gyro_channels"), std::string::npos) << m;
  }
  EXPECT_NO_THROW(mems_sim::validate_batch_size(c, 16384));  // exactly 2^26
  EXPECT_THROW(mems_sim::validate_batch_size(c, 16385), std::invalid_argument);
  c.channels = 2;
  c.gyro_channels = 2;
  EXPECT_NO_THROW(mems_sim::validate_batch_size(c, 1 << 24));
  EXPECT_THROW(mems_sim::validate_batch_size(c, (1 << 24) + 1), std::invalid_argument);
  EXPECT_THROW(mems_sim::validate_batch_size(c, 0), std::invalid_argument);
  EXPECT_THROW(mems_sim::validate_batch_size(c, ~std::uint64_t{0}), std::invalid_argument);
}

}  // namespace
