// End to end: `driftflow identify` (file_source -> model_identifier graph)
// prints identify.json whose best order and ADF agree with statsmodels.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "reference_fixture.hpp"
#include "test_support.hpp"

namespace model_identifier::test {
namespace {

TEST(CliIdentify, Arma11SeriesMatchesStatsmodels) {
  const auto& ref = reference()["series"]["arma11"];
  const auto x = ref["values"].get<std::vector<double>>();
  const driftflow::testing::ScratchDir dir("cli_arma11");
  const auto csv = dir / "arma11.csv";
  driftflow::testing::write_column(csv, x);
  // stdout is only the JSON; what the graph logs goes to stderr.
  const auto r = driftflow::testing::run_cli({"identify", csv.string()}, {.merge_stderr = false});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string& text = r.out;
  const auto j = nlohmann::json::parse(text);
  EXPECT_EQ(j["n"].get<std::size_t>(), x.size());
  EXPECT_EQ(j["best"]["p"], ref["best"]["p"]);
  EXPECT_EQ(j["best"]["q"], ref["best"]["q"]);
  EXPECT_EQ(j["best"]["trend"], ref["best"]["trend"]);
  ASSERT_EQ(j["adf"].size(), 3u);
  EXPECT_NEAR(j["adf"][1]["statistic"].get<double>(), ref["adf"][1]["statistic"].get<double>(),
              1e-6 * std::abs(ref["adf"][1]["statistic"].get<double>()));
  EXPECT_EQ(j["candidates"].size(), 32u);
}

}  // namespace
}  // namespace model_identifier::test
