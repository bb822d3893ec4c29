// Our ARMA fits reach the best optimum known for every candidate: the
// highest llf of several statsmodels fits (default, maxiter 1000, warm
// starts from the neighbouring orders and the other trend), made by
// tests/fixtures/model_identifier/make_best_known.py on twenty-six series,
// uncentered records, a random walk, a trending AR(1), sunspots and Nile
// among them (eighteen added later, to check the searches on series they
// were not tuned on). Our likelihood at statsmodels' parameters equals its llf, so
// both sides are compared on the same function.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "arma_fit.hpp"
#include "arma_likelihood.hpp"
#include "test_support.hpp"

namespace model_identifier::test {
namespace {

const nlohmann::json& best_known() {
  static const nlohmann::json j = driftflow::testing::read_json(
      std::string(DRIFTFLOW_FIXTURE_DIR) + "/model_identifier/best_known_llf.json");
  return j;
}

// Stored samples, or the first n of a record (this repository's data/ or
// the shared data folder, which is not part of the repository).
std::optional<std::vector<double>> samples(const nlohmann::json& s) {
  if (s.contains("values")) return s["values"].get<std::vector<double>>();
  const auto& src = s["source"];
  const std::string path = src.contains("file") ? std::string(DRIFTFLOW_SOURCE_DIR) + "/" +
                                                      src["file"].get<std::string>()
                                                : std::string(DRIFTFLOW_SHARED_DATA_DIR) + "/" +
                                                      src["shared_data_file"].get<std::string>();
  if (!std::filesystem::exists(path)) return std::nullopt;
  auto column =
      driftflow::testing::read_csv(path, {.delimiter = src["delimiter"].get<std::string>()[0],
                                          .header_lines = src["skip_lines"].get<std::size_t>()})
          .column(src["column"].get<std::size_t>() - 1);
  column.resize(s["n"].get<std::size_t>());
  return column;
}

std::vector<std::string> series_names() {
  std::vector<std::string> names;
  for (const auto& [name, _] : best_known()["series"].items()) names.push_back(name);
  return names;
}

class BestKnown : public ::testing::TestWithParam<std::string> {};

TEST_P(BestKnown, EveryCandidateReachesTheBestKnownOptimumAndTheChosenOrderIsWithin2Aic) {
  const auto& s = best_known()["series"][GetParam()];
  const auto x = samples(s);
  if (!x) GTEST_SKIP() << GetParam() << ": its record is absent (not part of the repository)";
  ASSERT_EQ(x->size(), s["n"].get<std::size_t>());
  const bool trends[] = {false, true};
  const std::vector<ArmaFit> ours = fit_arma_grid(*x, 3, 3, trends);
  double union_best_aic = INFINITY;
  for (const auto& ref : s["candidates"]) {
    const int p = ref["p"], q = ref["q"];
    const bool constant = ref["trend"] == "c";
    const auto it = std::find_if(ours.begin(), ours.end(), [&](const ArmaFit& f) {
      return f.p == p && f.q == q && f.constant == constant;
    });
    ASSERT_NE(it, ours.end());
    if (ref["llf"].is_null()) continue;  // every statsmodels fit rejected (see "rejected")
    const double best = ref["llf"];
    const std::string name = "ARMA(" + std::to_string(p) + "," + std::to_string(q) + ") trend " +
                             ref["trend"].get<std::string>();
    // The reference is a value of our likelihood: at statsmodels' own
    // parameters ours gives its llf.
    const auto params = ref["params"].get<std::vector<double>>();
    const std::size_t c0 = constant ? 1 : 0;
    const std::vector<double> ar(params.begin() + c0, params.begin() + c0 + p);
    const std::vector<double> ma(params.begin() + c0 + p, params.begin() + c0 + p + q);
    const double at_reference = ArmaLikelihood(*x, p, q, constant)
                                    .loglike(ar, ma, constant ? params[0] : 0.0, params.back());
    EXPECT_NEAR(at_reference, best, 1e-6 * std::abs(best) + 1e-6) << name;
    EXPECT_GE(it->llf, best - 0.02)
        << name << ": " << it->llf - best << " below the best known (statsmodels fit '"
        << ref["won_by"].get<std::string>() << "'); ours converged " << it->converged
        << ", gradient norm " << it->gradient_norm << ", starts tried " << it->starts_tried
        << ", won by " << it->start_won;
    const double k = it->parameter_count();
    union_best_aic = std::min(union_best_aic, -2.0 * std::max(it->llf, best) + 2.0 * k);
  }
  const ArmaFit& chosen = ours[best_fit(ours, Criterion::kAic)];
  EXPECT_LE(chosen.aic, union_best_aic + 2.0)
      << "chosen ARMA(" << chosen.p << "," << chosen.q << ") trend " << chosen.trend();
}

INSTANTIATE_TEST_SUITE_P(Series, BestKnown, ::testing::ValuesIn(series_names()),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace model_identifier::test
