// The scalar filter against hand-written equations: the study's "paper"
// covariance and the textbook one, step by step, and the steady gain against
// the closed-form solution of the scalar DARE.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "kalman_filter.hpp"
#include "riccati.hpp"

namespace {

using namespace ar_kalman;

std::vector<double> filter(const ArModel& m, FilterOptions o, const std::vector<double>& z,
                           std::vector<double>* innovation = nullptr) {
  auto f = make_filter(m, o);
  std::vector<double> out(z.size()), innov(z.size());
  f->run(z, out, innov, z.size(), 1, 0);
  if (innovation) *innovation = innov;
  return out;
}

TEST(ScalarFilter, PaperCovarianceReproducesTheStudysEquationsLiterally) {
  // The study: x^-_k = phi x_{k-1};  P^-_k = P_{k-1} + Q;  K_k = P^-_k / (P^-_k + R);
  //            x_k = x^-_k + K_k (z_k - x^-_k);  P_k = (1 - K_k) P^-_k.
  const double phi = 0.0316, Q = 0.002, R = 0.01, P0 = 0.5;
  const std::vector<double> z = {0.12, -0.05, 0.31, 0.02};
  // Step 1: x0 = 0, P0 = 0.5
  //   x1- = 0;  P1- = 0.502;  K1 = 0.502 / 0.512 = 0.98046875
  //   x1 = 0.98046875 * 0.12 = 0.11765625;  P1 = (1 - K1) * 0.502 = 0.0098046875
  // Step 2:
  //   x2- = 0.0316 * 0.11765625 = 0.0037179375;  P2- = 0.0118046875
  //   K2 = 0.0118046875 / 0.0218046875;  x2 = x2- + K2 (-0.05 - x2-)
  double x = 0, P = P0;
  std::vector<double> want;
  for (double zk : z) {
    const double x_prior = phi * x;
    const double P_prior = P + Q;
    const double K = P_prior / (P_prior + R);
    x = x_prior + K * (zk - x_prior);
    P = (1 - K) * P_prior;
    want.push_back(x);
  }
  EXPECT_NEAR(want[0], 0.11765625, 1e-15);  // the numbers written out above
  EXPECT_NEAR(want[1], 0.0037179375 + 0.0118046875 / 0.0218046875 * (-0.05 - 0.0037179375), 1e-15);
  FilterOptions o;
  o.covariance = Covariance::kPaper;
  o.p0 = P0;
  const auto got = filter({{phi}, Q, R}, o, z);
  for (std::size_t k = 0; k < z.size(); ++k) EXPECT_NEAR(got[k], want[k], 1e-15) << k;
}

TEST(ScalarFilter, TextbookCovarianceStepByStep) {
  const double phi = 0.9, q = 0.02, r = 0.05, P0 = 0.1;
  const std::vector<double> z = {0.3, 0.1, -0.2, 0.45, 0.05};
  double x = 0, P = P0;
  std::vector<double> want, want_innov;
  for (double zk : z) {
    const double x_prior = phi * x;
    const double P_prior = phi * phi * P + q;  // textbook: phi^2 P + q
    const double K = P_prior / (P_prior + r);
    want_innov.push_back(zk - x_prior);
    x = x_prior + K * (zk - x_prior);
    P = (1 - K) * P_prior;
    want.push_back(x);
  }
  FilterOptions o;
  o.p0 = P0;
  std::vector<double> innov;
  const auto got = filter({{phi}, q, r}, o, z, &innov);
  for (std::size_t k = 0; k < z.size(); ++k) {
    EXPECT_NEAR(got[k], want[k], 1e-15) << k;
    EXPECT_NEAR(innov[k], want_innov[k], 1e-15) << k;
  }
}

// Positive root of P^2 + (r (1 - a^2) - q) P - q r = 0, by the quadratic formula.
double closed_form_prior(double a, double q, double r) {
  const double b = r * (1 - a * a) - q;
  return (-b + std::sqrt(b * b + 4 * q * r)) / 2;
}

TEST(ScalarFilter, SteadyGainEqualsClosedFormDareSolution) {
  struct Case {
    double phi, q, r;
  };
  for (const Case c : {Case{0.0316, 9e-4, 4e-4}, Case{0.9, 0.01, 0.1}, Case{0.99, 1e-6, 1e-2},
                       Case{-0.5, 1.0, 1.0}, Case{0.3, 1e-3, 0.0}}) {
    const double P = closed_form_prior(c.phi, c.q, c.r);
    // The closed form satisfies the Riccati equation P = phi^2 P r / (P + r) + q.
    EXPECT_NEAR(P, c.phi * c.phi * P * c.r / (P + c.r) + c.q, 1e-14 * P);
    FilterOptions o;
    o.gain = Gain::kSteady;
    auto f = make_filter({{c.phi}, c.q, c.r}, o);
    EXPECT_NEAR(f->gain()[0], P / (P + c.r), 1e-13) << "phi=" << c.phi;
    EXPECT_NEAR(f->prior_variance(), P, 1e-13 * P);
    // And the adaptive recursion converges to the same gain.
    auto a = make_filter({{c.phi}, c.q, c.r}, {});
    std::vector<double> z(20000, 0.0), out(z.size());
    a->run(z, out, {}, z.size(), 1, 0);
    EXPECT_NEAR(a->gain()[0], P / (P + c.r), 1e-10) << "phi=" << c.phi;
  }
  // Paper covariance: P^2 - q P - q r = 0 (phi plays no role).
  FilterOptions o;
  o.gain = Gain::kSteady;
  o.covariance = Covariance::kPaper;
  auto f = make_filter({{0.0316}, 0.002, 0.01}, o);
  const double Pm = (0.002 + std::sqrt(0.002 * 0.002 + 4 * 0.002 * 0.01)) / 2;
  EXPECT_NEAR(f->gain()[0], Pm / (Pm + 0.01), 1e-14);
}

TEST(ScalarFilter, SteadyFilterIsTheConstantGainRecursion) {
  FilterOptions o;
  o.gain = Gain::kSteady;
  const double phi = 0.7, q = 0.03, r = 0.2;
  const std::vector<double> z = {1.0, -0.4, 0.25, 0.8, -1.1, 0.0, 0.6};
  const double P = closed_form_prior(phi, q, r), K = P / (P + r);
  auto f = make_filter({{phi}, q, r}, o);
  std::vector<double> out(z.size());
  f->run(z, out, {}, z.size(), 1, 0);
  double x = 0;
  for (std::size_t k = 0; k < z.size(); ++k) {
    x = phi * x + K * (z[k] - phi * x);
    EXPECT_NEAR(out[k], x, 1e-15);
  }
}

TEST(ScalarFilter, StridedChannelsAndModelUpdates) {
  // Two interleaved channels filtered by two filters equal filtering each alone.
  const std::vector<double> a = {0.1, 0.4, -0.2, 0.3}, b = {1.0, 0.9, 1.2, 0.7};
  std::vector<double> inter = {0.1, 1.0, 0.4, 0.9, -0.2, 1.2, 0.3, 0.7}, out(8);
  auto fa = make_filter({{0.5}, 0.1, 0.1}, {});
  auto fb = make_filter({{0.5}, 0.1, 0.1}, {});
  fa->run(inter, out, {}, 4, 2, 0);
  fb->run(inter, out, {}, 4, 2, 1);
  const auto wa = filter({{0.5}, 0.1, 0.1}, {}, a), wb = filter({{0.5}, 0.1, 0.1}, {}, b);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_DOUBLE_EQ(out[2 * k], wa[k]);
    EXPECT_DOUBLE_EQ(out[2 * k + 1], wb[k]);
  }
  // A new model changes the gain and keeps the state.
  FilterOptions o;
  o.gain = Gain::kSteady;
  auto f = make_filter({{0.5}, 0.1, 0.1}, o);
  std::vector<double> z = {1.0}, y(1);
  f->run(z, y, {}, 1, 1, 0);
  const double state = f->state();
  f->set_model({{0.5}, 0.1, 10.0});
  EXPECT_DOUBLE_EQ(f->state(), state);
  const double P = closed_form_prior(0.5, 0.1, 10.0);
  EXPECT_NEAR(f->gain()[0], P / (P + 10.0), 1e-14);
}

TEST(ScalarFilter, BadModelsAreRejectedWithTheReason) {
  auto message = [](const ArModel& m) -> std::string {
    try {
      make_filter(m, {});
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "accepted";
  };
  EXPECT_EQ(message({{}, 1, 1}), "accepted");  // AR(0): white_state_test.cpp
  EXPECT_NE(message({std::vector<double>(17, 0.01), 1, 1}).find("order"), std::string::npos);
  EXPECT_NE(message({{0.5}, -1, 1}).find("q must"), std::string::npos);
  EXPECT_NE(message({{0.5}, 1, std::nan("")}).find("r must"), std::string::npos);
  EXPECT_NE(message({{0.5}, 0, 0}).find("both 0"), std::string::npos);
  EXPECT_THROW(scalar_dare(0.5, -1, 1), std::invalid_argument);
  auto f = make_filter({{0.5}, 1, 1}, {});
  std::vector<double> z(3), out(2);
  EXPECT_THROW(f->run(z, out, {}, 3, 1, 0), std::invalid_argument);
  // Another order needs another filter (the state has the order's size).
  EXPECT_THROW(f->set_model({{0.5, 0.1}, 1, 1}), std::invalid_argument);
  EXPECT_THROW(f->set_model({{}, 1, 1}), std::invalid_argument);
}

}  // namespace
