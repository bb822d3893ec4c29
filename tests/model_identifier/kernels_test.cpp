// Small kernels against closed forms and published values.
#include <gtest/gtest.h>

#include <cmath>

#include "arma_fit.hpp"
#include "arma_likelihood.hpp"
#include "arma_transform.hpp"
#include "correlogram.hpp"
#include "identify.hpp"
#include "mackinnon.hpp"

namespace model_identifier {
namespace {

TEST(Kernels, Chi2SurvivalAgainstTables) {
  // Upper-tail points of the chi-square distribution (any statistics table).
  EXPECT_NEAR(chi2_sf(3.841458820694124, 1), 0.05, 1e-12);
  EXPECT_NEAR(chi2_sf(18.307038053275146, 10), 0.05, 1e-12);
  EXPECT_NEAR(chi2_sf(2.0, 2), std::exp(-1.0), 1e-14);  // closed form for df = 2
  EXPECT_NEAR(chi2_sf(0.0, 3), 1.0, 0.0);
}

TEST(Kernels, MacKinnonAsymptoticCriticalValues) {
  // MacKinnon (2010) b_inf for N = 1, "c": -3.43035, -2.86154, -2.56677.
  const auto c = mackinnon_critical_values(AdfRegression::kConstant, 1e300);
  EXPECT_NEAR(c[0], -3.43035, 1e-12);
  EXPECT_NEAR(c[1], -2.86154, 1e-12);
  EXPECT_NEAR(c[2], -2.56677, 1e-12);
  // The 1994 surfaces are calibrated so that the asymptotic 5% point has p ~ 0.05.
  EXPECT_NEAR(mackinnon_pvalue(-2.86154, AdfRegression::kConstant), 0.05, 2e-3);
  EXPECT_NEAR(mackinnon_pvalue(-3.41049, AdfRegression::kConstantTrend), 0.05, 2e-3);
  EXPECT_NEAR(mackinnon_pvalue(-1.94100, AdfRegression::kNone), 0.05, 2e-3);
  EXPECT_EQ(mackinnon_pvalue(5.0, AdfRegression::kConstant), 1.0);
  EXPECT_EQ(mackinnon_pvalue(-30.0, AdfRegression::kConstant), 0.0);
}

TEST(Kernels, StationarityTransformMatchesStatsmodelsAndRoundTrips) {
  // statsmodels.tsa.statespace.tools.constrain_stationary_univariate([0.5, -0.3, 0.2])
  const double u[3] = {0.5, -0.3, 0.2};
  double c[3], back[3];
  constrain_stationary(u, c);
  EXPECT_NEAR(c[0], -0.26235416, 1e-8);
  EXPECT_NEAR(c[1], 0.22484416, 1e-8);
  EXPECT_NEAR(c[2], -0.19611614, 1e-8);
  ASSERT_TRUE(unconstrain_stationary(c, back));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(back[i], u[i], 1e-12);
  const double unit_root[1] = {1.0};
  EXPECT_FALSE(is_stationary(unit_root));
}

TEST(Kernels, Ar1LikelihoodHasClosedForm) {
  // Exact AR(1) log-likelihood: stationary first term plus conditionals.
  const std::vector<double> y = {0.3, -0.2, 0.5, 0.1, -0.4, 0.2};
  const double phi = 0.6, mu = 0.05, s2 = 0.7;
  const double pi2 = 2.0 * 3.14159265358979323846;
  double want = -0.5 * (std::log(pi2 * s2 / (1 - phi * phi)) +
                        (y[0] - mu) * (y[0] - mu) * (1 - phi * phi) / s2);
  for (std::size_t t = 1; t < y.size(); ++t) {
    const double e = (y[t] - mu) - phi * (y[t - 1] - mu);
    want += -0.5 * (std::log(pi2 * s2) + e * e / s2);
  }
  const ArmaLikelihood l(y, 1, 0, true);
  const double ar[1] = {phi};
  EXPECT_NEAR(l.loglike(ar, {}, mu, s2), want, 1e-12);
}

TEST(Kernels, NoiseSplitReproducesTheArma11Autocovariances) {
  // AR(1) + noise with phi 0.9, q 0.1, r 1 has gamma_u(0) = q + r (1 + phi^2),
  // gamma_u(1) = -phi r; its ARMA(1,1) has theta solving
  // theta / (1 + theta^2) = gamma_u(1) / gamma_u(0).
  const double phi = 0.9, q = 0.1, r = 1.0;
  const double g0 = q + r * (1 + phi * phi), g1 = -phi * r;
  const double rho = g1 / g0;
  const double theta = (1 - std::sqrt(1 - 4 * rho * rho)) / (2 * rho);
  const double sigma2 = g1 / theta;
  NoiseSplit split;
  ASSERT_TRUE(arma11_noise_split(phi, theta, sigma2, split));
  EXPECT_NEAR(split.process_variance, q, 1e-12);
  EXPECT_NEAR(split.measurement_variance, r, 1e-12);
  EXPECT_FALSE(arma11_noise_split(0.5, 0.3, 1.0, split));  // same signs: r < 0
}

}  // namespace
}  // namespace model_identifier
