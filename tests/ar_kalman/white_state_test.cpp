// AR(0), a white state x_k = w_k observed as z_k = x_k + v_k: the Kalman
// filter is the constant gain K = q / (q + r) (the conditional mean of a
// Gaussian x given z = x + v), z itself when r = 0; and what white data
// can and cannot say about q and r.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "ar_model.hpp"
#include "kalman_filter.hpp"

namespace {

using namespace ar_kalman;

std::vector<double> white(std::size_t n, double sigma, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> d(0.0, sigma);
  std::vector<double> z(n);
  for (double& v : z) v = d(rng);
  return z;
}

TEST(WhiteState, FilterIsTheConstantGainQOverQPlusR) {
  const double q = 0.3, r = 0.7;
  const auto z = white(1000, 1.0, 3);
  for (Gain gain : {Gain::kAdaptive, Gain::kSteady}) {
    FilterOptions o;
    o.gain = gain;
    auto f = make_filter({{}, q, r}, o);
    EXPECT_TRUE(f->model().phi.empty());
    std::vector<double> y(z.size()), e(z.size());
    f->run(z, y, e, z.size(), 1, 0);
    for (std::size_t i = 0; i < z.size(); ++i) {
      ASSERT_NEAR(y[i], q / (q + r) * z[i], 1e-15) << i;
      ASSERT_EQ(e[i], z[i]) << i;  // the prediction of a white state is 0
    }
    ASSERT_EQ(f->gain().size(), 1u);
    EXPECT_NEAR(f->gain()[0], q / (q + r), 1e-15);
    EXPECT_NEAR(f->prior_variance(), q, 1e-15);  // P- = q: nothing carries over
  }
}

TEST(WhiteState, NoMeasurementNoisePassesZThrough) {
  const auto z = white(257, 2.0, 4);  // not a multiple of the 8-sample blocks
  for (Gain gain : {Gain::kAdaptive, Gain::kSteady}) {
    FilterOptions o;
    o.gain = gain;
    auto f = make_filter({{}, 4.0, 0.0}, o);
    std::vector<double> y(z.size());
    f->run(z, y, {}, z.size(), 1, 0);
    for (std::size_t i = 0; i < z.size(); ++i) ASSERT_EQ(y[i], z[i]) << i;
  }
}

TEST(WhiteState, StridedChannelsAndANewModelOfTheSameOrder) {
  auto f = make_filter({{}, 1.0, 1.0}, {});
  std::vector<double> z = {2.0, -1.0, 4.0, 8.0}, y(4, 0.0);
  f->run(z, y, {}, 2, 2, 1);  // channel 1 of 2
  EXPECT_EQ(y[0], 0.0);
  EXPECT_DOUBLE_EQ(y[1], -0.5);
  EXPECT_DOUBLE_EQ(y[3], 4.0);
  f->set_model({{}, 3.0, 1.0});
  f->run(z, y, {}, 1, 1, 0);  // the adaptive gain is computed at the next sample
  EXPECT_DOUBLE_EQ(f->gain()[0], 0.75);
  EXPECT_DOUBLE_EQ(y[0], 1.5);
  EXPECT_THROW(f->set_model({{0.5}, 1.0, 1.0}), std::invalid_argument);
}

TEST(WhiteState, PaperCovarianceFollowsItsRecursion) {
  // P- = P + q with P = P- r / (P- + r): K converges to the random-walk
  // gain P / (P + r), P = (q + sqrt(q^2 + 4 q r)) / 2 (scalar DARE, a = 1).
  FilterOptions o;
  o.covariance = Covariance::kPaper;
  const double q = 0.1, r = 1.0;
  auto f = make_filter({{}, q, r}, o);
  const auto z = white(2000, 1.0, 5);
  std::vector<double> y(z.size());
  f->run(z, y, {}, z.size(), 1, 0);
  const double p = (q + std::sqrt(q * q + 4 * q * r)) / 2;
  EXPECT_NEAR(f->gain()[0], p / (p + r), 1e-12);
}

TEST(WhiteState, EstimateSaysQAndRAreNotIdentifiable) {
  const std::vector<double> c = {2.5, 0.01, -0.02};
  const Estimate both = estimate_white_state(-1, -1, c, 6000);
  EXPECT_EQ(both.model.q, 2.5);
  EXPECT_EQ(both.model.r, 0.0);
  EXPECT_TRUE(both.model.phi.empty());
  EXPECT_TRUE(both.q_estimated && both.r_estimated);
  EXPECT_NE(both.note.find("not identifiable"), std::string::npos) << both.note;

  const Estimate only_r = estimate_white_state(0.5, -1, c, 6000);
  EXPECT_DOUBLE_EQ(only_r.model.r, 2.0);
  EXPECT_TRUE(only_r.note.empty());
  const Estimate only_q = estimate_white_state(-1, 2.0, c, 6000);
  EXPECT_DOUBLE_EQ(only_q.model.q, 0.5);

  // A given variance above the data's: the other is clamped at 0 and said.
  const Estimate clamped = estimate_white_state(-1, 3.0, c, 6000);
  EXPECT_EQ(clamped.model.q, 0.0);
  EXPECT_NE(clamped.note.find("< 0"), std::string::npos);
  EXPECT_THROW(estimate_white_state(-1, -1, std::vector<double>{0.0}, 100), std::runtime_error);
}

}  // namespace
