// ArmaLikelihood::profile_gradient: the filter on dual numbers
// (arma_tangent_filter.hpp) must give the profile log-likelihood's gradient
// that statsmodels' complex-step score gives (gradient_reference.json, made
// by make_gradient_reference.py beside it; near the unit circle, where
// statsmodels' filter is off, the dense exact likelihood's), its value must be profile()'s
// to the bit (at these points both run the Kalman steps: no MA root is near
// enough to the unit circle for profile() to take the augmented form of
// arma_initial_state.hpp), and through the transform's Jacobian it must be the gradient
// of the search's objective.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "arma_likelihood.hpp"
#include "arma_transform.hpp"
#include "dual.hpp"
#include "test_support.hpp"

namespace model_identifier {
namespace {

const nlohmann::json& gradient_reference() {
  static const nlohmann::json j = driftflow::testing::read_json(
      std::string(DRIFTFLOW_FIXTURE_DIR) + "/model_identifier/gradient_reference.json");
  return j;
}
const nlohmann::json& statsmodels_reference() {
  static const nlohmann::json j = driftflow::testing::read_json(
      std::string(DRIFTFLOW_FIXTURE_DIR) + "/model_identifier/statsmodels_reference.json");
  return j;
}

// Identity Jacobians: the gradient in (phi, theta).
std::vector<double> identity_rows(std::size_t rows, std::size_t k, std::size_t first_column) {
  std::vector<double> j(rows * k, 0.0);
  for (std::size_t i = 0; i < rows; ++i) j[i * k + first_column + i] = 1.0;
  return j;
}

TEST(ProfileGradient, MatchesStatsmodelsComplexStepScore) {
  const nlohmann::json& cases = gradient_reference().at("cases");
  ASSERT_EQ(cases.size(), 96u);
  for (const nlohmann::json& c : cases) {
    const std::string name = c.at("series");
    const std::vector<double> x = statsmodels_reference().at("series").at(name).at("values");
    const std::vector<double> phi = c.at("ar"), theta = c.at("ma");
    const bool constant = c.at("trend") == "c";
    const std::size_t p = phi.size(), q = theta.size(), k = p + q;
    const ArmaLikelihood likelihood(x, static_cast<int>(p), static_cast<int>(q), constant);
    std::vector<double> gradient(k);
    const ArmaLikelihood::Profile at = likelihood.profile_gradient(
        phi, theta, identity_rows(p, k, 0), identity_rows(q, k, p), static_cast<int>(k), gradient);
    const std::string where = name + " trend " + std::string(c.at("trend")) + " ARMA(" +
                              std::to_string(p) + "," + std::to_string(q) + ")";
    const double llf = c.at("llf");
    EXPECT_NEAR(at.llf, llf, 1e-8 * std::abs(llf)) << where;
    EXPECT_NEAR(at.mean, c.at("mean").get<double>(), 1e-6) << where;
    const std::vector<double> expected = c.at("gradient");
    double scale = 1.0;
    for (double g : expected) scale = std::max(scale, std::abs(g));
    for (std::size_t j = 0; j < k; ++j)
      EXPECT_NEAR(gradient[j], expected[j], 1e-6 * scale) << where << ", entry " << j;
    // The same point's plain profile: the dual numbers carry the values
    // through the same operations.
    const ArmaLikelihood::Profile plain = likelihood.profile(phi, theta);
    EXPECT_EQ(at.llf, plain.llf) << where;
    EXPECT_EQ(at.sigma2, plain.sigma2) << where;
  }
}

TEST(ProfileGradient, ThroughTheTransformIsTheGradientInTheSearchParameters) {
  // The search's objective: llf at phi = constrain(u_ar), theta =
  // -constrain(u_ma) (arma_fit.cpp); the chain rule through
  // constrain_stationary_jacobian against central differences of it.
  const std::vector<double> x = statsmodels_reference().at("series").at("arma11").at("values");
  const int p = 2, q = 2;
  const ArmaLikelihood likelihood(x, p, q, true);
  auto point = [](const std::vector<double>& u, std::vector<double>& phi,
                  std::vector<double>& theta, std::vector<double>* dphi,
                  std::vector<double>* dtheta) {
    double jp[4], jq[4];
    constrain_stationary_jacobian(std::span(u).subspan(0, 2), phi, jp);
    constrain_stationary_jacobian(std::span(u).subspan(2, 2), theta, jq);
    for (double& v : theta) v = -v;
    if (!dphi) return;
    dphi->assign(8, 0.0);
    dtheta->assign(8, 0.0);
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) {
        (*dphi)[i * 4 + j] = jp[i * 2 + j];
        (*dtheta)[i * 4 + 2 + j] = -jq[i * 2 + j];
      }
  };
  for (const std::vector<double>& u :
       {std::vector<double>{0.7, -0.2, 0.3, 0.1}, std::vector<double>{-1.5, 0.4, 2.0, -0.8},
        std::vector<double>{8.0, -3.0, -6.0, 1.2}}) {
    std::vector<double> phi(2), theta(2), dphi, dtheta, gradient(4);
    point(u, phi, theta, &dphi, &dtheta);
    likelihood.profile_gradient(phi, theta, dphi, dtheta, 4, gradient);
    for (int j = 0; j < 4; ++j) {
      // Five-point central difference.
      const double h = 1e-4 * std::max(1.0, std::abs(u[j]));
      auto at = [&](double step) {
        std::vector<double> moved = u;
        moved[j] += step;
        point(moved, phi, theta, nullptr, nullptr);
        return likelihood.profile(phi, theta).llf;
      };
      const double central = (-at(2 * h) + 8 * at(h) - 8 * at(-h) + at(-2 * h)) / (12 * h);
      EXPECT_NEAR(gradient[j], central, 1e-6 * std::max(1.0, std::abs(central)))
          << "u[" << j << "] = " << u[j];
    }
  }
}

TEST(ConstrainStationaryJacobian, ValuesAreTheTransformsAndDerivativesItsSlopes) {
  // Order 1 in closed form (statsmodels' sign): phi = -u / sqrt(1 + u^2),
  // d phi / du = -(1 + u^2)^(-3/2).
  for (double u : {-3.0, -0.5, 0.0, 0.25, 40.0}) {
    double phi, jac, plain;
    constrain_stationary_jacobian(std::span(&u, 1), std::span(&phi, 1), std::span(&jac, 1));
    constrain_stationary(std::span(&u, 1), std::span(&plain, 1));
    EXPECT_EQ(phi, plain);
    EXPECT_NEAR(phi, -u / std::sqrt(1 + u * u), 1e-15);
    EXPECT_NEAR(jac, -std::pow(1 + u * u, -1.5), 1e-15);
  }
  // Order 5 against central differences.
  const std::vector<double> u{0.4, -1.1, 0.7, 2.5, -0.3};
  std::vector<double> out(5), plain(5), jac(25);
  constrain_stationary_jacobian(u, out, jac);
  constrain_stationary(u, plain);
  EXPECT_EQ(out, plain);
  for (int j = 0; j < 5; ++j) {
    std::vector<double> up = u, down = u, f_up(5), f_down(5);
    up[j] += 1e-6;
    down[j] -= 1e-6;
    constrain_stationary(up, f_up);
    constrain_stationary(down, f_down);
    for (int i = 0; i < 5; ++i)
      EXPECT_NEAR(jac[i * 5 + j], (f_up[i] - f_down[i]) / 2e-6, 1e-8) << i << ", " << j;
  }
}

TEST(ProfileGradient, RefusesMoreParametersThanItCarries) {
  const std::vector<double> x(50, 1.0);
  const ArmaLikelihood likelihood(x, 1, 0, false);
  const std::vector<double> phi{0.5};
  std::vector<double> gradient(kTangents + 1);
  EXPECT_THROW(likelihood.profile_gradient(phi, {}, std::vector<double>(kTangents + 1), {},
                                           kTangents + 1, gradient),
               std::invalid_argument);
  std::vector<double> two(2);
  EXPECT_THROW(likelihood.profile_gradient(phi, {}, std::vector<double>(1), {}, 2, two),
               std::invalid_argument);
}

}  // namespace
}  // namespace model_identifier
