// search_arma and take_search: the searches of one candidate run apart and
// are taken in a fixed order, so fit_arma_grid's result does not depend on
// which search finished first. Checked on a seeded ARMA(1,1) series: the
// bookkeeping (evaluations, starts, the winning label), that an end is taken
// only where it is higher than the fit at the time it is taken, and that a
// start outside the stationary region is refused without a search.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "arma_fit.hpp"

namespace model_identifier {
namespace {

std::vector<double> arma11_series() {
  std::mt19937_64 engine(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> y(600);
  double e_prev = 0, y_prev = 0;
  for (double& v : y) {
    const double e = noise(engine);
    v = 0.6 * y_prev + e + 0.3 * e_prev;
    y_prev = v, e_prev = e;
  }
  return y;
}

TEST(SearchTake, EndsAreTakenInOrderWhereHigherAndEverySearchIsCounted) {
  const std::vector<double> y = arma11_series();
  const ArmaFit optimum = fit_arma(y, 1, 1, false, false);
  ASSERT_TRUE(optimum.converged);
  // A fit well below the optimum, as a candidate's fit is before its warm
  // starts: both searches end above it.
  ArmaFit low = optimum;
  low.llf -= 50;
  ArmaSearch a = search_arma(y, low, std::vector<double>{0.1}, std::vector<double>{0.0});
  ArmaSearch b = search_arma(y, low, std::vector<double>{0.9}, std::vector<double>{-0.5});
  ASSERT_TRUE(a.ran && b.ran);
  ASSERT_TRUE(a.higher && b.higher);
  EXPECT_NEAR(a.fit.llf, optimum.llf, 1e-6);
  EXPECT_NEAR(b.fit.llf, optimum.llf, 1e-6);
  const bool a_first = a.fit.llf >= b.fit.llf;
  const double best = std::max(a.fit.llf, b.fit.llf);
  const int spent = a.evaluations + b.evaluations;

  ArmaFit fit = low;
  EXPECT_TRUE(take_search(fit, std::move(a), "a"));
  // b is taken only if it ended strictly higher than a.
  EXPECT_EQ(take_search(fit, std::move(b), "b"), !a_first);
  EXPECT_EQ(fit.llf, best);
  EXPECT_EQ(fit.start_won, a_first ? "a" : "b");
  EXPECT_EQ(fit.starts_tried, low.starts_tried + 2);
  EXPECT_EQ(fit.evaluations, low.evaluations + 2 + spent);
}

TEST(SearchTake, AnEndNotAboveTheFitIsCountedButNotTaken) {
  const std::vector<double> y = arma11_series();
  ArmaFit high = fit_arma(y, 1, 1, false, false);
  high.llf += 1;  // above anything a search can reach
  ArmaSearch s = search_arma(y, high, std::vector<double>{0.2}, std::vector<double>{0.1});
  ASSERT_TRUE(s.ran);
  EXPECT_FALSE(s.higher);
  const int spent = s.evaluations;
  ArmaFit fit = high;
  EXPECT_FALSE(take_search(fit, std::move(s), "s"));
  EXPECT_EQ(fit.llf, high.llf);
  EXPECT_EQ(fit.start_won, high.start_won);
  EXPECT_EQ(fit.starts_tried, high.starts_tried + 1);
  EXPECT_EQ(fit.evaluations, high.evaluations + 1 + spent);
}

TEST(SearchTake, AStartOutsideTheStationaryRegionIsNotSearched) {
  const std::vector<double> y = arma11_series();
  const ArmaFit fit0 = fit_arma(y, 1, 1, false, false);
  ArmaSearch s = search_arma(y, fit0, std::vector<double>{1.5}, std::vector<double>{0.0});
  EXPECT_FALSE(s.ran);
  EXPECT_EQ(s.evaluations, 0);
  ArmaFit fit = fit0;
  EXPECT_FALSE(take_search(fit, std::move(s), "s"));
  EXPECT_EQ(fit.starts_tried, fit0.starts_tried);
  EXPECT_EQ(fit.evaluations, fit0.evaluations);
  // Nor is a non-invertible MA part.
  EXPECT_FALSE(search_arma(y, fit0, std::vector<double>{0.5}, std::vector<double>{-1.2}).ran);
}

}  // namespace
}  // namespace model_identifier
