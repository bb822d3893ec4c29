// Agreement with statsmodels 0.13 on the fixture series (see
// tests/fixtures/model_identifier/make_fixtures.py for every call).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "adf.hpp"
#include "arma_fit.hpp"
#include "arma_likelihood.hpp"
#include "correlogram.hpp"
#include "identify.hpp"
#include "reference_fixture.hpp"
#include "test_support.hpp"

namespace model_identifier::test {

const nlohmann::json& reference() {
  static const nlohmann::json j = driftflow::testing::read_json(
      std::string(DRIFTFLOW_FIXTURE_DIR) + "/model_identifier/statsmodels_reference.json");
  return j;
}

std::optional<std::vector<double>> series_values(const std::string& name) {
  const auto& s = reference()["series"][name];
  if (s.contains("values")) return s["values"].get<std::vector<double>>();
  const std::string path =
      std::string(DRIFTFLOW_SHARED_DATA_DIR) + "/" + s["data_file"].get<std::string>();
  if (!std::filesystem::exists(path)) return std::nullopt;
  const auto column = s["column"].get<std::size_t>();  // 1-based
  // The RepoIMU layout: two header lines, ';' between fields.
  auto out =
      driftflow::testing::read_csv(path, {.delimiter = ';', .header_lines = 2}).column(column - 1);
  if (s.value("centered", false)) {
    double mean = 0;
    for (double v : out) mean += v;
    mean /= static_cast<double>(out.size());
    for (double& v : out) v -= mean;
  }
  return out;
}

namespace {

AdfRegression regression_of(const std::string& r) {
  if (r == "n") return AdfRegression::kNone;
  if (r == "c") return AdfRegression::kConstant;
  return AdfRegression::kConstantTrend;
}

AdfAutolag autolag_of(const std::string& a) {
  if (a == "AIC") return AdfAutolag::kAic;
  if (a == "BIC") return AdfAutolag::kBic;
  if (a == "t-stat") return AdfAutolag::kTStat;
  return AdfAutolag::kNone;
}

class Reference : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    auto v = series_values(GetParam());
    if (!v) GTEST_SKIP() << "real data folder " << DRIFTFLOW_SHARED_DATA_DIR << " is absent";
    x_ = std::move(*v);
    ref_ = &reference()["series"][GetParam()];
  }
  std::vector<double> x_;
  const nlohmann::json* ref_ = nullptr;
};

TEST_P(Reference, AdfMatchesAdfuller) {
  for (const auto& r : (*ref_)["adf"]) {
    AdfOptions options;
    options.regression = regression_of(r["regression"]);
    options.autolag = autolag_of(r["autolag"]);
    options.maxlag = r["maxlag"];
    const AdfResult got = adf_test(x_, options);
    SCOPED_TRACE("regression " + r["regression"].get<std::string>() + ", autolag " +
                 r["autolag"].get<std::string>());
    const double stat = r["statistic"];
    EXPECT_NEAR(got.statistic, stat, 1e-6 * std::abs(stat));
    EXPECT_EQ(got.usedlag, r["usedlag"].get<int>());
    EXPECT_EQ(got.nobs, r["nobs"].get<int>());
    EXPECT_NEAR(got.pvalue, r["pvalue"].get<double>(), 1e-4);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(got.critical[i], r["critical"][i].get<double>(), 1e-12);
  }
}

// The ADF statistic does not depend on the record's unit (the level, its
// differences and the residuals scale together; the constant and trend
// absorb the rest), so statsmodels' values hold for the record in any unit:
// in nano-units or giga-units the regression is no more rank deficient.
TEST_P(Reference, AdfMatchesAdfullerInAnyUnit) {
  for (const double unit : {1e-100, 1e-12, 1e12, 1e100}) {
    std::vector<double> scaled = x_;
    for (double& v : scaled) v *= unit;
    for (const auto& r : (*ref_)["adf"]) {
      AdfOptions options;
      options.regression = regression_of(r["regression"]);
      options.autolag = autolag_of(r["autolag"]);
      options.maxlag = r["maxlag"];
      SCOPED_TRACE("unit " + std::to_string(std::log10(unit)) + ", regression " +
                   r["regression"].get<std::string>() + ", autolag " +
                   r["autolag"].get<std::string>());
      const AdfResult got = adf_test(scaled, options);
      const double stat = r["statistic"];
      EXPECT_NEAR(got.statistic, stat, 1e-6 * std::abs(stat));
      EXPECT_EQ(got.usedlag, r["usedlag"].get<int>());
      EXPECT_EQ(got.nobs, r["nobs"].get<int>());
    }
  }
}

TEST_P(Reference, AcfAndPacfMatch) {
  const auto want_acf = (*ref_)["acf"].get<std::vector<double>>();
  const auto got_acf = acf(x_, 40);
  ASSERT_EQ(got_acf.size(), want_acf.size());
  for (std::size_t k = 0; k < want_acf.size(); ++k)
    EXPECT_NEAR(got_acf[k], want_acf[k], 1e-10) << k;
  const std::pair<const char*, PacfMethod> methods[] = {{"ywadjusted", PacfMethod::kYuleWalker},
                                                        {"ywm", PacfMethod::kYuleWalkerMle},
                                                        {"ols", PacfMethod::kOls}};
  for (const auto& [name, method] : methods) {
    const auto want = (*ref_)["pacf"][name].get<std::vector<double>>();
    const auto got = pacf(x_, 40, method);
    for (std::size_t k = 0; k < want.size(); ++k) EXPECT_NEAR(got[k], want[k], 1e-10) << name << k;
  }
}

// Our likelihood at statsmodels' estimates must reproduce its llf: a check
// of the Kalman likelihood that does not depend on either optimizer.
TEST_P(Reference, LikelihoodAtReferenceParamsMatches) {
  for (const auto& c : (*ref_)["candidates"]) {
    const int p = c["p"], q = c["q"];
    const bool constant = c["trend"] == "c";
    const auto params = c["params"].get<std::vector<double>>();
    const std::size_t off = constant ? 1 : 0;
    const std::vector<double> ar(params.begin() + off, params.begin() + off + p);
    const std::vector<double> ma(params.begin() + off + p, params.begin() + off + p + q);
    const ArmaLikelihood likelihood(x_, p, q, constant);
    const double llf = likelihood.loglike(ar, ma, constant ? params[0] : 0.0, params.back());
    EXPECT_NEAR(llf, c["llf"].get<double>(), 1e-6 * std::abs(c["llf"].get<double>()))
        << "ARMA(" << p << "," << q << ") trend " << c["trend"];
  }
}

// Per-candidate agreement with ARIMA(p, 0, q).fit(). Both maximize the same
// likelihood (checked above), but statsmodels stops its L-BFGS after 50
// iterations or on a loose tolerance, and over-parameterized candidates have
// several maxima, so the rule is:
//  - p + q <= 1 (one well-defined maximum): AIC within 0.05, except for the
//    random walk, whose AR/MA estimate sits at the unit-root boundary where
//    statsmodels stops early (ours is then higher, see the next rule);
//  - every candidate: within 0.05, or ours is the higher maximum of the same
//    likelihood (lower AIC); a worse maximum than statsmodels' (by < 5) is
//    tolerated only for p + q >= 5, where the likelihood is multi-modal.
TEST_P(Reference, CandidatesMatchArima) {
  IdentifyOptions options;
  const Identification id = identify(x_, options);
  const auto& cands = (*ref_)["candidates"];
  ASSERT_EQ(id.candidates.size(), cands.size());
  const bool unit_root = GetParam() == "random_walk";
  int higher = 0;
  for (std::size_t i = 0; i < cands.size(); ++i) {
    const ArmaFit& got = id.candidates[i];
    const auto& want = cands[i];
    ASSERT_EQ(got.p, want["p"].get<int>());
    ASSERT_EQ(got.q, want["q"].get<int>());
    ASSERT_EQ(std::string(got.trend()), want["trend"].get<std::string>());
    SCOPED_TRACE("ARMA(" + std::to_string(got.p) + "," + std::to_string(got.q) + ") trend " +
                 std::string(got.trend()));
    const double d = got.aic - want["aic"].get<double>();
    if (got.p + got.q <= 1 && !unit_root) {
      EXPECT_NEAR(d, 0.0, 0.05);
    }
    if (got.p + got.q >= 5) {
      EXPECT_LT(d, 5.0);
    } else {
      EXPECT_LT(d, 0.05);
    }
    if (d < -0.05) ++higher;
    EXPECT_NEAR(got.bic - got.aic, want["bic"].get<double>() - want["aic"].get<double>(), 1e-9);
  }
  std::printf("[ info ] %s: %d of %zu candidates reach a higher likelihood than statsmodels\n",
              GetParam().c_str(), higher, cands.size());
  EXPECT_NEAR(id.ar1_ls, (*ref_)["ar1_ls"].get<double>(), 1e-12);
}

// The chosen order is statsmodels' except where statsmodels' optimizer
// stopped short on some candidate: there our choice must have the lower
// AIC (a higher maximum of the same likelihood, as shown by
// LikelihoodAtReferenceParamsMatches and CandidatesMatchArima).
TEST_P(Reference, BestOrderMatchesArima) {
  const Identification id = identify(x_, IdentifyOptions{});
  const auto& best = id.candidates[id.best];
  const auto& want = (*ref_)["best"];
  const bool same = best.p == want["p"].get<int>() && best.q == want["q"].get<int>() &&
                    std::string(best.trend()) == want["trend"].get<std::string>();
  // Where our optimizer finds a higher maximum than statsmodels' default fit
  // (warm starts from the neighbouring orders, see fit_arma_grid), AIC can
  // pick another order: then ours must be better by AIC, by more than rounding.
  // On ARMA(1,1) the restarts (perturbed_starts.hpp) find an ARMA(3,3)
  // maximum 5 units above statsmodels' (a nearly cancelling complex pair
  // at modulus 0.997), enough for AIC to prefer it.
  if (GetParam() == "white_noise" || GetParam() == "random_walk" || GetParam() == "ar1_0p0316" ||
      GetParam() == "trend_ar1" || GetParam() == "arma11") {
    EXPECT_FALSE(same) << "statsmodels now finds the better candidate: tighten this test";
    EXPECT_LT(best.aic, want["aic"].get<double>() - 0.05);
  } else {
    EXPECT_TRUE(same) << "ours ARMA(" << best.p << "," << best.q << ") " << best.trend()
                      << ", statsmodels ARMA(" << want["p"] << "," << want["q"] << ") "
                      << want["trend"];
    EXPECT_LT(best.aic, want["aic"].get<double>() + 0.05);
    // Residual whiteness depends on the estimates: compare where they agree.
    const auto& lb = (*ref_)["ljung_box"];
    EXPECT_EQ(id.ljung_box.lags, lb["lags"].get<int>());
    if (std::abs(best.aic - want["aic"].get<double>()) < 0.05) {
      EXPECT_NEAR(id.ljung_box.statistic, lb["statistic"].get<double>(),
                  2e-2 * std::max(1.0, lb["statistic"].get<double>()));
    }
  }
}

// The whole identification of a record in another unit: statsmodels' best
// order, and its AIC moved by the change of unit, 2 n ln(unit) (the record
// times u has density u^-n times the record's at the same model).
TEST(ReferenceInAnotherUnit, IdentifyFindsStatsmodelsOrderAtItsShiftedAic) {
  const auto& ref = reference()["series"]["ar1_0p8"];
  const auto& want = ref["best"];
  for (const double unit : {1e-12, 1e12}) {
    std::vector<double> x = *series_values("ar1_0p8");
    for (double& v : x) v *= unit;
    SCOPED_TRACE("unit " + std::to_string(std::log10(unit)));
    const Identification id = identify(x, IdentifyOptions{});
    const ArmaFit& best = id.candidates[id.best];
    EXPECT_EQ(best.p, want["p"].get<int>());
    EXPECT_EQ(best.q, want["q"].get<int>());
    EXPECT_EQ(std::string(best.trend()), want["trend"].get<std::string>());
    const double shift = 2.0 * static_cast<double>(x.size()) * std::log(unit);
    EXPECT_NEAR(best.aic, want["aic"].get<double>() + shift, 0.05);
  }
}

INSTANTIATE_TEST_SUITE_P(Statsmodels, Reference,
                         ::testing::Values("white_noise", "ar1_0p0316", "ar1_0p8", "ar2", "arma11",
                                           "random_walk", "trend_ar1", "repoimu_tstick_z"));

}  // namespace
}  // namespace model_identifier::test
