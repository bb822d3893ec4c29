// perturbed_starts: the restarts of a multi-modal ARMA optimum, checked on
// polynomials built from known roots (closed forms: the coefficients of
// prod (1 - lambda_i z)).
#include "perturbed_starts.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "arma_transform.hpp"

namespace model_identifier {
namespace {

std::vector<double> negated(std::vector<double> v) {
  for (double& x : v) x = -x;
  return v;
}

void expect_coefficients(const std::vector<double>& got, const std::vector<double>& want,
                         const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(got[i], want[i], 1e-12) << what << i;
}

TEST(PerturbedStarts, NearlyCancellingRealPairIsRemovedAndReflected) {
  // AR: (1 - 0.5 z)(1 - 0.3 z) = 1 - 0.8 z + 0.15 z^2, phi = (0.8, -0.15);
  // MA: 1 - 0.52 z, theta = -0.52. The pair 0.5 / 0.52 nearly cancels.
  const std::vector<double> ar{0.8, -0.15}, ma{-0.52};
  const std::vector<ArmaStart> starts = perturbed_starts(ar, ma);
  ASSERT_EQ(starts.size(), 2u);
  // Removed: AR 1 - 0.3 z (and a zero root), MA 1.
  EXPECT_STREQ(starts[0].label, "restart: cancelling roots removed");
  expect_coefficients(starts[0].ar, {0.3, 0.0}, "removed ar ");
  expect_coefficients(starts[0].ma, {0.0}, "removed ma ");
  // Reflected to -0.51: AR (1 + 0.51 z)(1 - 0.3 z) = 1 + 0.21 z - 0.153 z^2,
  // MA 1 + 0.51 z.
  EXPECT_STREQ(starts[1].label, "restart: cancelling roots reflected");
  expect_coefficients(starts[1].ar, {-0.21, 0.153}, "reflected ar ");
  expect_coefficients(starts[1].ma, {0.51}, "reflected ma ");
}

TEST(PerturbedStarts, ComplexPairIsReplacedWithItsConjugate) {
  // AR and MA each with a complex pair, 0.8 e^{+-0.5i} and 0.82 e^{+-0.52i}:
  // (1 - 2 r cos(w) z + r^2 z^2).
  const double ra = 0.8, wa = 0.5, rm = 0.82, wm = 0.52;
  const std::vector<double> ar{2 * ra * std::cos(wa), -ra * ra};
  const std::vector<double> ma{-2 * rm * std::cos(wm), rm * rm};
  const std::vector<ArmaStart> starts = perturbed_starts(ar, ma);
  ASSERT_EQ(starts.size(), 2u);
  // Removed: both conjugates of each pair at 0, so every coefficient is 0.
  EXPECT_STREQ(starts[0].label, "restart: cancelling roots removed");
  expect_coefficients(starts[0].ar, {0.0, 0.0}, "removed ar ");
  expect_coefficients(starts[0].ma, {0.0, 0.0}, "removed ma ");
  // Reflected: both polynomials get the pair -m, -conj(m), m the midpoint of
  // the two roots: 1 + 2 Re(m) z + |m|^2 z^2.
  const std::complex<double> m = 0.5 * (std::polar(ra, wa) + std::polar(rm, wm));
  EXPECT_STREQ(starts[1].label, "restart: cancelling roots reflected");
  expect_coefficients(starts[1].ar, {-2 * m.real(), -std::norm(m)}, "reflected ar ");
  expect_coefficients(starts[1].ma, {2 * m.real(), std::norm(m)}, "reflected ma ");
}

TEST(PerturbedStarts, RealRootNearAComplexOneMovesToARealPlace) {
  // AR root 0.7 (real), MA pair 0.7 +- 0.05i (within 0.1 of it): the
  // reflected start must keep real coefficients of a polynomial whose
  // moved roots are real, -0.7 in the AR part and twice in the MA part.
  const std::vector<double> ar{0.7};
  const std::vector<double> ma{-1.4, 0.7 * 0.7 + 0.05 * 0.05};
  const std::vector<ArmaStart> starts = perturbed_starts(ar, ma);
  ASSERT_EQ(starts.size(), 2u);
  expect_coefficients(starts[1].ar, {-0.7}, "reflected ar ");
  expect_coefficients(starts[1].ma, {1.4, 0.49}, "reflected ma ");
}

TEST(PerturbedStarts, RootNearTheUnitCircleIsPulledInsideAndPushedTowardsIt) {
  // AR(1) at 0.995 with an MA root far from it: pulled to 0.9, and pushed
  // to a tenth of its distance from the circle, 1 - 0.005 / 10.
  const std::vector<ArmaStart> starts =
      perturbed_starts(std::vector<double>{0.995}, std::vector<double>{0.4});
  ASSERT_EQ(starts.size(), 2u);
  EXPECT_STREQ(starts[0].label, "restart: root near the unit circle pulled inside");
  expect_coefficients(starts[0].ar, {0.9}, "ar ");
  expect_coefficients(starts[0].ma, {0.4}, "ma ");
  EXPECT_STREQ(starts[1].label, "restart: root near the unit circle pushed towards it");
  expect_coefficients(starts[1].ar, {0.9995}, "pushed ar ");
  expect_coefficients(starts[1].ma, {0.4}, "pushed ma ");
  // An MA root at -0.99 (theta 0.99): pulled to -0.9, pushed to -0.999.
  const std::vector<ArmaStart> ma_starts =
      perturbed_starts(std::vector<double>{0.2}, std::vector<double>{0.99});
  ASSERT_EQ(ma_starts.size(), 2u);
  expect_coefficients(ma_starts[0].ma, {0.9}, "ma ");
  expect_coefficients(ma_starts[1].ma, {0.999}, "pushed ma ");
  expect_coefficients(ma_starts[1].ar, {0.2}, "pushed ar ");
}

TEST(PerturbedStarts, AComplexPairNearTheCircleIsPushedAsAPair) {
  // AR(2) with inverse roots 0.99 e^(+-i pi/4): both pushed to modulus
  // 0.999, so phi = (2 m cos(pi/4), -m^2) with m = 0.999.
  const double m0 = 0.99, m1 = 0.999, c = std::cos(std::numbers::pi / 4);
  const std::vector<ArmaStart> starts =
      perturbed_starts(std::vector<double>{2 * m0 * c, -m0 * m0}, std::vector<double>{});
  ASSERT_EQ(starts.size(), 2u);
  expect_coefficients(starts[1].ar, {2 * m1 * c, -m1 * m1}, "pushed ar ");
}

TEST(PerturbedStarts, NoneForAnOrdinaryOptimum) {
  // AR root 0.5, MA root -0.3: far apart, both well inside.
  EXPECT_TRUE(perturbed_starts(std::vector<double>{0.5}, std::vector<double>{0.3}).empty());
  EXPECT_TRUE(perturbed_starts(std::vector<double>{}, std::vector<double>{}).empty());
  EXPECT_TRUE(perturbed_starts(std::vector<double>{0.5, -0.2}, std::vector<double>{}).empty());
}

// On random stationary / invertible optima: a removed pair leaves a zero
// root in both polynomials (their last coefficients 0), and every start
// differs from the optimum it restarts.
TEST(PerturbedStarts, RemovedPairsLeaveZeroRootsAndEveryStartMoves) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  int with_starts = 0, removed_total = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const int p = 1 + trial % 3, q = 1 + (trial / 3) % 3;
    std::vector<double> x(static_cast<std::size_t>(p + q));
    for (double& v : x) v = u(rng);
    std::vector<double> ar(static_cast<std::size_t>(p)), ma(static_cast<std::size_t>(q));
    constrain_stationary(std::span(x).subspan(0, p), ar);
    constrain_stationary(std::span(x).subspan(p, q), ma);
    ma = negated(ma);  // theta of an invertible 1 + theta(z), as the search's
    int removed = 0;
    for (const ArmaStart& s : perturbed_starts(ar, ma)) {
      ++with_starts;
      ASSERT_EQ(s.ar.size(), ar.size());
      ASSERT_EQ(s.ma.size(), ma.size());
      double moved = 0;
      for (std::size_t i = 0; i < ar.size(); ++i)
        moved = std::max(moved, std::abs(s.ar[i] - ar[i]));
      for (std::size_t i = 0; i < ma.size(); ++i)
        moved = std::max(moved, std::abs(s.ma[i] - ma[i]));
      EXPECT_GT(moved, 1e-6) << s.label;
      if (std::string(s.label) == "restart: cancelling roots removed") {
        ++removed;
        EXPECT_NEAR(s.ar.back(), 0.0, 1e-12);
        EXPECT_NEAR(s.ma.back(), 0.0, 1e-12);
      }
    }
    removed_total += removed;
  }
  EXPECT_GT(with_starts, 50);  // the draws do reach both shapes
  EXPECT_GT(removed_total, 5);
}

}  // namespace
}  // namespace model_identifier
