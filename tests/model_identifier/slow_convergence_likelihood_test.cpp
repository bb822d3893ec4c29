// The exact likelihood where the Kalman covariance converges slowly (an MA
// root near the unit circle: after the first Riccati steps the
// Chandrasekhar recursions carry the filter), against the dense Gaussian
// density with the closed-form ARMA(1,1) autocovariances.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "arma_likelihood.hpp"

namespace model_identifier {
namespace {

// log N(y; mu 1, Gamma), Gamma Toeplitz with
//   g0 = s2 (1 + 2 phi theta + theta^2) / (1 - phi^2),
//   g1 = s2 (1 + phi theta)(phi + theta) / (1 - phi^2),  g_h = phi g_{h-1}.
double dense_arma11_loglike(const std::vector<double>& y, double phi, double theta, double mu,
                            double s2) {
  const Eigen::Index n = static_cast<Eigen::Index>(y.size());
  std::vector<double> g(y.size());
  g[0] = s2 * (1 + 2 * phi * theta + theta * theta) / (1 - phi * phi);
  g[1] = s2 * (1 + phi * theta) * (phi + theta) / (1 - phi * phi);
  for (std::size_t h = 2; h < g.size(); ++h) g[h] = phi * g[h - 1];
  Eigen::MatrixXd cov(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) cov(i, j) = g[static_cast<std::size_t>(std::abs(i - j))];
  const Eigen::LLT<Eigen::MatrixXd> llt(cov);
  Eigen::VectorXd d(n);
  for (Eigen::Index i = 0; i < n; ++i) d[i] = y[static_cast<std::size_t>(i)] - mu;
  const Eigen::VectorXd z = llt.matrixL().solve(d);
  double log_det = 0;
  for (Eigen::Index i = 0; i < n; ++i) log_det += 2 * std::log(llt.matrixL()(i, i));
  return -0.5 *
         (static_cast<double>(n) * std::log(2 * std::numbers::pi) + log_det + z.squaredNorm());
}

TEST(SlowConvergenceLikelihood, NearNonInvertibleMaEqualsTheDenseGaussianDensity) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> e(0.0, 1.0);
  std::vector<double> y(600);
  for (double& v : y) v = 3.0 + e(rng);
  for (const double theta : {-0.95, -0.99, -0.998}) {  // convergence rate theta^2 per step
    for (const double phi : {0.3, 0.97}) {
      const ArmaLikelihood likelihood(y, 1, 1, true);
      const double ours =
          likelihood.loglike(std::vector<double>{phi}, std::vector<double>{theta}, 2.9, 1.3);
      const double dense = dense_arma11_loglike(y, phi, theta, 2.9, 1.3);
      EXPECT_NEAR(ours, dense, 1e-9 * std::abs(dense)) << "phi " << phi << " theta " << theta;
    }
  }
}

// Short records whose Riccati steps settle at step 8, 16 or 32 (a change
// of P below 1e-5 of its scale) and go on with the Chandrasekhar
// recursions from there, and others that do not settle before 64: every
// one the dense Gaussian density.
TEST(SlowConvergenceLikelihood, ShortRecordsEqualTheDenseDensityWhereverTheRiccatiStepsEnd) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> e(0.0, 1.0);
  for (const std::size_t n : {40u, 100u, 300u}) {
    std::vector<double> y(n);
    for (double& v : y) v = -1.0 + e(rng);
    for (const double theta : {0.1, -0.6, 0.8, -0.9, 0.97}) {  // convergence rate theta^2 per step
      // Not nearer the unit circle: the dense density in double precision
      // is then the less accurate of the two (the test below).
      for (const double phi : {-0.7, 0.2, 0.9}) {
        const ArmaLikelihood likelihood(y, 1, 1, true);
        const double ours =
            likelihood.loglike(std::vector<double>{phi}, std::vector<double>{theta}, -1.1, 0.8);
        const double dense = dense_arma11_loglike(y, phi, theta, -1.1, 0.8);
        EXPECT_NEAR(ours, dense, 1e-11 * std::abs(dense))
            << "n " << n << " phi " << phi << " theta " << theta;
      }
    }
  }
}

// An AR root next to the unit circle with no mean, on data far from zero
// (a trend-n fit of an uncentered record near its supremum): the
// stationary P_0 is of order 1e8, the Chandrasekhar recursions take over
// after two steps, and the result must still be the Gaussian density,
// computed here in long double from the closed-form autocovariances.
TEST(SlowConvergenceLikelihood, RootNextToTheUnitCircleOnUncenteredDataEqualsTheDenseDensity) {
  using Real = long double;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> e(0.0, 0.08);
  std::vector<double> y(500);
  for (double& v : y) v = -9.8 + e(rng);
  const Eigen::Index n = static_cast<Eigen::Index>(y.size());
  for (const double gap : {1e-4, 1e-6, 1e-8, 5e-9}) {
    const Real phi = 1 - static_cast<Real>(gap), theta = -0.95L;
    std::vector<Real> g(y.size());
    g[0] = (1 + 2 * phi * theta + theta * theta) / (1 - phi * phi);
    g[1] = (1 + phi * theta) * (phi + theta) / (1 - phi * phi);
    for (std::size_t h = 2; h < g.size(); ++h) g[h] = phi * g[h - 1];
    Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic> cov(n, n);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j) cov(i, j) = g[static_cast<std::size_t>(std::abs(i - j))];
    const Eigen::LLT<Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>> llt(cov);
    Eigen::Matrix<Real, Eigen::Dynamic, 1> d(n);
    for (Eigen::Index i = 0; i < n; ++i) d[i] = y[static_cast<std::size_t>(i)];
    const Eigen::Matrix<Real, Eigen::Dynamic, 1> z = llt.matrixL().solve(d);
    Real log_det = 0;
    for (Eigen::Index i = 0; i < n; ++i) log_det += 2 * std::log(llt.matrixL()(i, i));
    // Profiled over sigma^2, as ArmaLikelihood::profile.
    const Real dense = -0.5L * static_cast<Real>(n) *
                           (std::log(2 * std::numbers::pi_v<Real>) + 1 +
                            std::log(z.squaredNorm() / static_cast<Real>(n))) -
                       0.5L * log_det;
    const ArmaLikelihood likelihood(y, 1, 1, false);
    const double ours = likelihood
                            .profile(std::vector<double>{static_cast<double>(phi)},
                                     std::vector<double>{static_cast<double>(theta)})
                            .llf;
    EXPECT_NEAR(ours, static_cast<double>(dense), 1e-7) << "1 - phi = " << gap;
  }
}

}  // namespace
}  // namespace model_identifier
