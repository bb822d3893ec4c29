// The process / measurement noise split by exact likelihood of AR(p) +
// white measurement noise, against statsmodels' SARIMAX(order=(p, 0, 0),
// measurement_error=True) on the fixture series
// (tests/fixtures/model_identifier/make_noise_split.py lists every call).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "ar_noise_model.hpp"
#include "reference_fixture.hpp"
#include "test_support.hpp"

namespace model_identifier::test {
namespace {

const nlohmann::json& noise_reference() {
  static const nlohmann::json j = driftflow::testing::read_json(
      std::string(DRIFTFLOW_FIXTURE_DIR) + "/model_identifier/noise_split_reference.json");
  return j;
}

// The series as the fixture fitted it: centered by its mean. Samples are
// stored here, or are statsmodels_reference.json's series of the same name
// (stored there, or read from shared/data as that fixture says).
std::optional<std::vector<double>> centered(const std::string& name) {
  const auto& s = noise_reference()["series"][name];
  auto values = s.contains("values") ? std::optional(s["values"].get<std::vector<double>>())
                                     : series_values(name);
  if (!values) return std::nullopt;
  double mean = 0.0;
  for (double v : *values) mean += v;
  mean /= static_cast<double>(values->size());
  for (double& v : *values) v -= mean;
  return values;
}

std::vector<std::string> series_names() {
  std::vector<std::string> names;
  for (const auto& [name, value] : noise_reference()["series"].items()) names.push_back(name);
  return names;
}

class NoiseSplit : public ::testing::TestWithParam<std::string> {};

TEST_P(NoiseSplit, LikelihoodAtStatsmodelsParametersEqualsItsLlf) {
  const auto z = centered(GetParam());
  if (!z) GTEST_SKIP() << "real recordings not present";
  for (const auto& fit : noise_reference()["series"][GetParam()]["fits"]) {
    const int p = fit["p"];
    const auto params = fit["params"].get<std::vector<double>>();
    const std::vector<double> phi(params.begin(), params.begin() + p);
    // statsmodels' order: phi, r (var.measurement_error), q (sigma2).
    const double ours = ar_noise_loglike(*z, phi, params[p + 1], params[p]);
    EXPECT_NEAR(ours, fit["loglike_at_params"].get<double>(),
                1e-6 * std::abs(fit["loglike_at_params"].get<double>()))
        << "p = " << p;
  }
}

TEST_P(NoiseSplit, OurMaximumIsAtLeastTheBestStatsmodelsFit) {
  const auto z = centered(GetParam());
  if (!z) GTEST_SKIP() << "real recordings not present";
  for (const auto& ref : noise_reference()["series"][GetParam()]["fits"]) {
    const int p = ref["p"];
    const ArNoiseFit fit = fit_ar_noise(*z, p);
    EXPECT_GE(fit.llf, ref["llf"].get<double>() - 0.02) << "p = " << p;
    EXPECT_EQ(fit.starts_tried, 3);
    if (!fit.identifiable) {
      EXPECT_FALSE(fit.note.empty()) << "p = " << p;
      continue;
    }
    // A higher maximum than statsmodels' (the T-stick record at p = 2: 13
    // units) is another optimum: nothing to compare it with.
    if (fit.llf > ref["llf"].get<double>() + 0.02) continue;
    // Identified at the same optimum: the same parameters and errors.
    const auto params = ref["params"].get<std::vector<double>>();
    // statsmodels' order: phi, r, q; ours: phi, q, r. A null standard
    // error is one statsmodels' Hessian could not give.
    const auto& se = ref["bse_approx"];
    const double q = params[p + 1], r = params[p];
    EXPECT_NEAR(fit.q / q, 1.0, 0.01) << "q, p = " << p;
    EXPECT_NEAR(fit.r / r, 1.0, 0.01) << "r, p = " << p;
    auto compare = [&](double ours, const nlohmann::json& theirs, const std::string& what) {
      if (theirs.is_null()) return;
      EXPECT_NEAR(ours / theirs.get<double>(), 1.0, 0.05)
          << "standard error of " << what << ", p = " << p;
    };
    for (int k = 0; k < p; ++k) compare(fit.std_errors[k], se[k], "phi_" + std::to_string(k + 1));
    compare(fit.std_errors[p], se[p + 1], "q");
    compare(fit.std_errors[p + 1], se[p], "r");
  }
}

INSTANTIATE_TEST_SUITE_P(Fixture, NoiseSplit, ::testing::ValuesIn(series_names()));

TEST(NoiseSplitTruth, ArOnePlusNoiseIsRecoveredWithinThreeStandardErrors) {
  const auto& s = noise_reference()["series"]["ar1_noise"];
  const auto z = centered("ar1_noise");
  const ArNoiseFit fit = fit_ar_noise(*z, 1);
  ASSERT_TRUE(fit.identifiable) << fit.note;
  EXPECT_NEAR(fit.phi[0], s["truth"]["phi"][0].get<double>(), 3 * fit.std_errors[0]);
  EXPECT_NEAR(fit.q, s["truth"]["q"].get<double>(), 3 * fit.std_errors[1]);
  EXPECT_NEAR(fit.r, s["truth"]["r"].get<double>(), 3 * fit.std_errors[2]);
}

TEST(NoiseSplitTruth, WhiteNoiseIsSaidNotToSeparateQFromR) {
  const auto z = centered("white_noise");
  const ArNoiseFit fit = fit_ar_noise(*z, 1);
  EXPECT_FALSE(fit.identifiable);
  EXPECT_NE(fit.note.find("q"), std::string::npos) << fit.note;
}

TEST(NoiseSplitTruth, BadOrdersAndShortRecordsAreRefused) {
  const std::vector<double> z(100, 1.0);
  EXPECT_THROW(fit_ar_noise(z, 0), std::invalid_argument);
  EXPECT_THROW(fit_ar_noise(z, kMaxArNoiseOrder + 1), std::invalid_argument);
  EXPECT_THROW(fit_ar_noise(std::vector<double>(20, 1.0), 2), std::invalid_argument);
  const std::vector<double> phi = {1.0};  // not stationary
  EXPECT_EQ(ar_noise_loglike(z, phi, 1.0, 1.0), -INFINITY);
}

}  // namespace
}  // namespace model_identifier::test
