// choose_best (identify.hpp): the best candidate by the criterion whose
// residuals at its optimum are finite; one whose residuals overflow is
// passed over with a note, not an identification that fails.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "arma_fit.hpp"
#include "identify.hpp"

namespace model_identifier {
namespace {

std::vector<double> ar1_series() {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> e(0.0, 1.0);
  std::vector<double> y(400);
  double prev = 0;
  for (double& v : y) v = prev = 0.6 * prev + e(rng);
  return y;
}

std::vector<ArmaFit> ar_candidates(const std::vector<double>& y) {
  return {fit_arma(y, 0, 0, false), fit_arma(y, 1, 0, false), fit_arma(y, 2, 0, false)};
}

TEST(ChooseBest, TheSmallestCriterionWithFiniteResidualsWinsWithoutANote) {
  const std::vector<double> y = ar1_series();
  const std::vector<ArmaFit> fits = ar_candidates(y);
  std::vector<double> standardized;
  std::vector<std::string> notes;
  EXPECT_EQ(choose_best(y, fits, Criterion::kAic, standardized, notes),
            best_fit(fits, Criterion::kAic));
  EXPECT_TRUE(notes.empty());
  ASSERT_EQ(standardized.size(), y.size());
  for (double v : standardized) EXPECT_TRUE(std::isfinite(v));
}

TEST(ChooseBest, ACandidateWhoseResidualsAreNotFiniteIsPassedOverWithANote) {
  const std::vector<double> y = ar1_series();
  std::vector<ArmaFit> fits = ar_candidates(y);
  const std::size_t first = best_fit(fits, Criterion::kAic);
  // A variance of 0 makes every standardized residual e / sqrt(0 F)
  // infinite, as an optimum where the filter lost its precision would.
  fits[first].sigma2 = 0.0;
  std::vector<double> standardized;
  std::vector<std::string> notes;
  const std::size_t chosen = choose_best(y, fits, Criterion::kAic, standardized, notes);
  EXPECT_NE(chosen, first);
  std::vector<ArmaFit> others = fits;
  others.erase(others.begin() + static_cast<std::ptrdiff_t>(first));
  EXPECT_EQ(fits[chosen].aic, others[best_fit(others, Criterion::kAic)].aic);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("ARMA(" + std::to_string(fits[first].p) + ",0) trend n not chosen"),
            std::string::npos)
      << notes[0];
  for (double v : standardized) EXPECT_TRUE(std::isfinite(v));
}

TEST(ChooseBest, NoCandidateWithFiniteResidualsIsAClearError) {
  const std::vector<double> y = ar1_series();
  std::vector<ArmaFit> fits = ar_candidates(y);
  for (ArmaFit& f : fits) f.sigma2 = 0.0;
  std::vector<double> standardized;
  std::vector<std::string> notes;
  try {
    choose_best(y, fits, Criterion::kAic, standardized, notes);
    FAIL() << "no candidate has finite residuals, yet one was chosen";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no ARMA candidate has finite residuals"),
              std::string::npos);
  }
  EXPECT_EQ(notes.size(), fits.size());
}

}  // namespace
}  // namespace model_identifier
