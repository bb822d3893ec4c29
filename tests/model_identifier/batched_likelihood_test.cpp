// ArmaLikelihood::profiles runs the filters of up to twelve parameter points
// interleaved (arma_filter.hpp); each point's profile must be the one
// profile() gives alone, to the bit, whatever the points beside it: a
// filter that converges within the Riccati steps, one whose gain becomes
// steady in the middle of the record (Chandrasekhar, then steady) and one
// that never converges within it (an MA root at 0.999), in every mix.
// minimize_bfgs with a batch objective must reach the same minimum.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "ar_noise_model.hpp"
#include "arma_filter.hpp"
#include "arma_likelihood.hpp"
#include "quasi_newton.hpp"

namespace model_identifier {
namespace {

double binomial(int n, int k) {
  return std::tgamma(n + 1) / (std::tgamma(k + 1) * std::tgamma(n - k + 1));
}

// Coefficients of (1 - b L)^p as an AR polynomial 1 - phi_1 L - ...:
// phi_j = -C(p, j) (-b)^j; and of (1 - a L)(1 - 0.5 L)^(q-1) as an MA
// polynomial 1 + theta_1 L + ... (one root at 1/a, the others well inside).
std::vector<double> ar_of(int p, double b) {
  std::vector<double> phi;
  for (int j = 1; j <= p; ++j) phi.push_back(-binomial(p, j) * std::pow(-b, j));
  return phi;
}
std::vector<double> ma_of(int q, double a) {
  std::vector<double> poly{1.0};
  for (int j = 0; j < q; ++j) {
    const double root = j == 0 ? a : 0.5;
    poly.push_back(0.0);
    for (std::size_t i = poly.size() - 1; i > 0; --i) poly[i] -= root * poly[i - 1];
  }
  return std::vector<double>(poly.begin() + 1, poly.end());
}

class BatchedLikelihoodPath : public ::testing::TestWithParam<bool> {
 protected:
  void SetUp() override { arma_filter::allow_vector_kernels(GetParam()); }
  void TearDown() override { arma_filter::allow_vector_kernels(true); }
};

// Both paths: the AVX2 kernels (where the processor has them) and the
// scalar lanes a processor without them runs.
INSTANTIATE_TEST_SUITE_P(Kernels, BatchedLikelihoodPath, ::testing::Values(true, false),
                         [](const auto& info) { return info.param ? "vectors" : "scalar"; });

TEST_P(BatchedLikelihoodPath, EveryPointEqualsItsOwnProfileToTheBit) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> e(0.0, 0.05);
  std::vector<double> y(3000);
  double level = 0;
  for (double& v : y) v = 9.8 + (level = 0.7 * level + e(rng));  // far from zero: trend n is hard
  for (const auto& [p, q] : {std::pair{1, 0}, {0, 1}, {1, 1}, {2, 2}, {3, 2}, {3, 3}}) {
    for (const bool constant : {false, true}) {
      const ArmaLikelihood likelihood(y, p, q, constant);
      std::vector<double> phis, thetas, by_steps_tolerance;
      std::size_t points = 0;
      for (const double b : {0.2, 0.9, 0.99, 0.5}) {
        for (const double a : {0.3, 0.97, 0.999, 0.6}) {
          const std::vector<double> phi = ar_of(p, b), theta = ma_of(q, a);
          phis.insert(phis.end(), phi.begin(), phi.end());
          thetas.insert(thetas.end(), theta.begin(), theta.end());
          // With a triple AR root at 0.99 and the MA root 0.999 the profile
          // integrates the state out after its Riccati steps
          // (arma_initial_state.hpp), while the steps below run the
          // Chandrasekhar recursions from an ill-conditioned P_0 to the end,
          // which drift by 2e-6 of the llf (on initial_state_test.cpp's
          // series with the exact llf: 1.6e-6 off there, the augmented
          // form 3.5e-7).
          by_steps_tolerance.push_back(p == 3 && b == 0.99 && a == 0.999 ? 1e-5 : 1e-9);
          ++points;
        }
      }
      // Every group size up to three vectors of four and one more, and
      // every offset of the points within a group.
      for (std::size_t first = 0; first < points; ++first) {
        for (std::size_t count = 1; first + count <= points && count <= 13; ++count) {
          std::vector<ArmaLikelihood::Profile> batch(count);
          likelihood.profiles(std::span<const double>(phis).subspan(first * p, count * p),
                              std::span<const double>(thetas).subspan(first * q, count * q), batch);
          for (std::size_t i = 0; i < count; ++i) {
            const std::size_t point = first + i;
            const ArmaLikelihood::Profile alone =
                likelihood.profile(std::span<const double>(phis).subspan(point * p, p),
                                   std::span<const double>(thetas).subspan(point * q, q));
            const std::string where =
                "ARMA(" + std::to_string(p) + "," + std::to_string(q) + (constant ? ") c" : ") n") +
                ", point " + std::to_string(point) + " of a group of " + std::to_string(count);
            ASSERT_TRUE(std::isfinite(alone.llf)) << where;
            EXPECT_EQ(batch[i].llf, alone.llf) << where;
            EXPECT_EQ(batch[i].mean, alone.mean) << where;
            EXPECT_EQ(batch[i].sigma2, alone.sigma2) << where;
            // The interleaved kernels against the step-by-step filter that
            // residuals() runs (another code path): the same density.
            if (count == 1) {
              std::vector<double> raw, standardized;
              const auto phi = std::span<const double>(phis).subspan(point * p, p);
              const auto theta = std::span<const double>(thetas).subspan(point * q, q);
              likelihood.residuals(phi, theta, alone.mean, alone.sigma2, raw, standardized);
              double by_steps = 0;
              for (std::size_t t = 0; t < raw.size(); ++t) {
                const double variance = std::pow(raw[t] / standardized[t], 2);
                by_steps -= 0.5 * (std::log(2 * std::numbers::pi * variance) +
                                   standardized[t] * standardized[t]);
              }
              EXPECT_NEAR(by_steps, alone.llf, by_steps_tolerance[point] * std::abs(alone.llf))
                  << where;
            }
          }
        }
      }
    }
  }
}

// The AVX2 kernels take shortcuts the scalar lanes do not (the steady
// steps stop stepping the series of ones once its state is at a fixed
// point) and run the augmented form (arma_initial_state.hpp) in kernels
// of their own: each must leave every sum as the scalar lanes make it, to
// the bit, on models whose steady state begins early (MA root 0.3), late
// (0.97) and never within the record (0.999: the augmented form).
TEST(BatchedLikelihood, TheVectorKernelsGiveTheScalarLanesBits) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> e(0.0, 0.05);
  std::vector<double> y(5000);
  double level = 0;
  // Near zero, so that the GLS correction sy1 / s11 shows in every bit of the mean.
  for (double& v : y) v = 0.02 + (level = 0.5 * level + e(rng));
  for (const auto& [p, q] : {std::pair{1, 0}, {0, 1}, {1, 1}, {2, 2}, {3, 3}}) {
    for (const bool constant : {false, true}) {
      const ArmaLikelihood likelihood(y, p, q, constant);
      std::vector<double> phis, thetas;
      for (const double b : {0.2, 0.9, 0.5}) {
        for (const double a : {0.3, 0.97, 0.999, 0.6}) {
          const std::vector<double> phi = ar_of(p, b), theta = ma_of(q, a);
          phis.insert(phis.end(), phi.begin(), phi.end());
          thetas.insert(thetas.end(), theta.begin(), theta.end());
        }
      }
      for (const std::size_t count :
           {std::size_t{1}, std::size_t{4}, std::size_t{9}, std::size_t{12}}) {
        std::vector<ArmaLikelihood::Profile> vectors(count), scalar(count);
        const auto phi = std::span<const double>(phis).first(count * p);
        const auto theta = std::span<const double>(thetas).first(count * q);
        likelihood.profiles(phi, theta, vectors);
        arma_filter::allow_vector_kernels(false);
        likelihood.profiles(phi, theta, scalar);
        arma_filter::allow_vector_kernels(true);
        for (std::size_t i = 0; i < count; ++i) {
          const std::string where = "ARMA(" + std::to_string(p) + "," + std::to_string(q) +
                                    (constant ? ") c" : ") n") + ", point " + std::to_string(i) +
                                    " of " + std::to_string(count);
          EXPECT_EQ(vectors[i].llf, scalar[i].llf) << where;
          EXPECT_EQ(vectors[i].mean, scalar[i].mean) << where;
          EXPECT_EQ(vectors[i].sigma2, scalar[i].sigma2) << where;
        }
      }
    }
  }
}

TEST(BatchedLikelihood, ProfilesRefusesCoefficientCountsThatDoNotMatchThePoints) {
  const std::vector<double> y(100, 1.0);
  const ArmaLikelihood likelihood(y, 2, 1, true);
  std::vector<ArmaLikelihood::Profile> out(2);
  EXPECT_THROW(likelihood.profiles(std::vector<double>(3), std::vector<double>(2), out),
               std::invalid_argument);
}

TEST(BatchedLikelihood, BfgsWithABatchObjectiveReachesTheSameMinimum) {
  // Rosenbrock's function plus a quadratic: a curved valley, where the
  // batched line search (steps up to 4) must not lose the minimum the
  // one-by-one search finds. A batch objective that gave other values than
  // the point objective would not converge to (1, 1, 0).
  const Objective f = [](std::span<const double> x) {
    return 100 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1 - x[0], 2) + 0.5 * x[2] * x[2];
  };
  int batches = 0;
  const BatchObjective batch = [&](std::span<const double> points, std::span<double> values) {
    ++batches;
    for (std::size_t i = 0; i < values.size(); ++i) values[i] = f(points.subspan(i * 3, 3));
  };
  for (const std::vector<double>& start :
       {std::vector<double>{-1.2, 1.0, 0.3}, {2.0, -1.0, -5.0}, {0.0, 0.0, 0.0}}) {
    const QuasiNewtonResult alone = minimize_bfgs(f, start);
    const QuasiNewtonResult batched = minimize_bfgs(f, start, {}, batch);
    EXPECT_TRUE(alone.converged);
    EXPECT_TRUE(batched.converged);
    for (const QuasiNewtonResult* r : {&alone, &batched}) {
      EXPECT_NEAR(r->x[0], 1.0, 1e-6);
      EXPECT_NEAR(r->x[1], 1.0, 1e-6);
      EXPECT_NEAR(r->x[2], 0.0, 1e-6);
      EXPECT_LT(r->gradient_norm, 1e-6);
    }
  }
  EXPECT_GT(batches, 10);
}

}  // namespace
}  // namespace model_identifier

namespace model_identifier {
namespace {

// The AR + noise fit searches ArmaLikelihood with measurement noise,
// profiled over q; ar_noise_loglike is the companion-form filter of
// AR(p) + noise written apart (ar_noise_model.cpp). At the profiled q the
// two must give the same density, for small and large noise and roots near
// the unit circle, in a batch of mixed points.
TEST(BatchedLikelihood, MeasurementNoiseProfileEqualsTheArPlusNoiseDensity) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> e(0.0, 1.0);
  std::vector<double> z(4000);
  double state = 0;
  for (double& v : z) v = (state = 0.95 * state + 0.1 * e(rng)) + 0.2 * e(rng);
  for (int p = 1; p <= 3; ++p) {
    const ArmaLikelihood likelihood(z, p, 0, false);
    std::vector<double> phis, noises;
    for (const double b : {0.3, 0.95, 0.99}) {
      for (const double h : {0.0, 1e-3, 4.0, 1e3}) {
        const std::vector<double> phi = ar_of(p, b);
        phis.insert(phis.end(), phi.begin(), phi.end());
        noises.push_back(h);
      }
    }
    std::vector<ArmaLikelihood::Profile> out(noises.size());
    likelihood.profiles(phis, {}, out, noises);
    for (std::size_t i = 0; i < noises.size(); ++i) {
      const auto phi = std::span<const double>(phis).subspan(i * p, p);
      const double direct = ar_noise_loglike(z, phi, out[i].sigma2, noises[i] * out[i].sigma2);
      // 1e-7: a triple root at 0.99 makes the stationary covariance's
      // solve ill-conditioned (1e-8 relative apart between the two forms);
      // a wrong formula would be off by whole units.
      EXPECT_NEAR(out[i].llf, direct, 1e-7 * std::abs(direct))
          << "p " << p << " point " << i << " noise " << noises[i];
    }
  }
}

}  // namespace
}  // namespace model_identifier
