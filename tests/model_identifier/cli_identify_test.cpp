// End to end: `driftflow identify` (file_source -> model_identifier graph)
// prints identify.json whose best order and ADF agree with statsmodels.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "reference_fixture.hpp"
#include "test_support.hpp"

namespace model_identifier::test {
namespace {

// `driftflow identify` on a fixture series written as a one-column CSV in
// `dir`, with `extra` arguments: its identify.json (stdout is only the
// JSON; what the graph logs goes to stderr).
nlohmann::json identify_series(const std::filesystem::path& dir, const std::string& name,
                               const std::vector<std::string>& extra = {}) {
  const auto csv = dir / (name + ".csv");
  driftflow::testing::write_column(
      csv, reference()["series"][name]["values"].get<std::vector<double>>());
  std::vector<std::string> args{"identify", csv.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  const auto r = driftflow::testing::run_cli(args, {.merge_stderr = false});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

// AR(2): a series whose best order statsmodels' fits find (on ARMA(1,1)
// our restarts find a higher ARMA(3,3) maximum, see reference_test.cpp).
TEST(CliIdentify, Ar2SeriesMatchesStatsmodels) {
  const auto& ref = reference()["series"]["ar2"];
  const driftflow::testing::ScratchDir dir("cli_ar2");
  const auto j = identify_series(dir, "ar2");
  EXPECT_EQ(j["n"].get<std::size_t>(), ref["values"].size());
  EXPECT_EQ(j["best"]["p"], ref["best"]["p"]);
  EXPECT_EQ(j["best"]["q"], ref["best"]["q"]);
  EXPECT_EQ(j["best"]["trend"], ref["best"]["trend"]);
  ASSERT_EQ(j["adf"].size(), 3u);
  EXPECT_NEAR(j["adf"][1]["statistic"].get<double>(), ref["adf"][1]["statistic"].get<double>(),
              1e-6 * std::abs(ref["adf"][1]["statistic"].get<double>()));
  EXPECT_EQ(j["candidates"].size(), 32u);
}

// A record laid out as the shared recordings are (two header lines, ';'
// between fields): --skip-lines and --delimiter reach its file_source;
// several columns are refused (identify analyses one), never cut to the
// first.
TEST(CliIdentify, TextRecordOptionsAndOneColumnOnly) {
  const auto& ref = reference()["series"]["ar2"];
  const auto values = ref["values"].get<std::vector<double>>();
  const driftflow::testing::ScratchDir dir("cli_layout");
  std::ofstream csv(dir / "laid_out.csv");
  csv << "recorded by a logger\nindex;ar2\n";
  for (std::size_t i = 0; i < values.size(); ++i) csv << i << ';' << values[i] << '\n';
  csv.close();
  const std::string path = (dir / "laid_out.csv").string();
  const auto r = driftflow::testing::run_cli(
      {"identify", path, "--skip-lines", "2", "--delimiter", "semicolon", "--column", "2"},
      {.merge_stderr = false});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["n"].get<std::size_t>(), values.size());
  EXPECT_EQ(j["best"]["p"], ref["best"]["p"]);
  EXPECT_EQ(j["best"]["q"], ref["best"]["q"]);

  // A column by its name in one of the skipped lines (--header-line).
  const auto named = driftflow::testing::run_cli(
      {"identify", path, "--skip-lines", "2", "--header-line", "2", "--column", "ar2"},
      {.merge_stderr = false});
  ASSERT_EQ(named.exit_code, 0) << named.err;
  EXPECT_EQ(nlohmann::json::parse(named.out)["best"], j["best"]);
  const auto beyond = driftflow::testing::run_cli(
      {"identify", path, "--skip-lines", "1", "--header-line", "2", "--column", "ar2"});
  EXPECT_EQ(beyond.exit_code, 2) << beyond.out;
  EXPECT_NE(beyond.out.find("driftflow identify: --header-line 2: the column names are one of "
                            "the lines skipped; give --skip-lines 2 or more"),
            std::string::npos)
      << beyond.out;

  const auto two = driftflow::testing::run_cli({"identify", path, "--column", "1,2"});
  EXPECT_EQ(two.exit_code, 2);
  EXPECT_NE(two.out.find("--column 1,2: identify analyses one column"), std::string::npos)
      << two.out;
  // An order out of the node's range is said of the option.
  const auto order = driftflow::testing::run_cli({"identify", path, "--max-p", "-1"});
  EXPECT_EQ(order.exit_code, 2);
  EXPECT_NE(order.out.find("driftflow identify: --max-p -1: expected a value in [0, "),
            std::string::npos)
      << order.out;
  // So are the other options the verb passes to its graph's nodes (before:
  // "identify:15:3: node 'identifier': parameter 'criterion' ...", a line of
  // a graph the user never wrote, or exit 1 once the source read the file).
  for (const auto& [args, said] :
       {std::pair<std::vector<std::string>, std::string>{
            {"--criterion", "hqic"}, "--criterion hqic: expected one of aic|bic, got 'hqic'"},
        {{"--column", "0"},
         "--column 0: parameter 'columns' (0): '0' is not a 1-based column number"},
        {{"--delimiter", "pipe"}, "--delimiter pipe: expected one of auto|"},
        {{"--skip-lines", "-1"}, "--skip-lines -1: expected a value in [0, "}}) {
    std::vector<std::string> command{"identify", path};
    command.insert(command.end(), args.begin(), args.end());
    const auto bad = driftflow::testing::run_cli(command);
    EXPECT_EQ(bad.exit_code, 2) << bad.out;
    EXPECT_NE(bad.out.find("driftflow identify: " + said), std::string::npos) << bad.out;
  }
  const auto binary =
      driftflow::testing::run_cli({"identify", (dir / "r.f32").string(), "--channels", "0"});
  EXPECT_EQ(binary.exit_code, 2) << binary.out;
  EXPECT_NE(binary.out.find("driftflow identify: --channels 0: expected a value in [1, "),
            std::string::npos)
      << binary.out;
}

// --no-restarts (the node's restarts = false) runs the grid's searches
// alone; the restarts only add searches after them, so every candidate's
// maximum is at least as high with them. On the ARMA(1,1) series they lift
// ARMA(3,3) trend c far enough for AIC to pick it; without them the choice
// is statsmodels' ARMA(1,1).
TEST(CliIdentify, RestartsOnlyRaiseMaximaAndCanBeSwitchedOff) {
  const auto& ref = reference()["series"]["arma11"];
  const driftflow::testing::ScratchDir dir("cli_restarts");
  const auto with = identify_series(dir, "arma11");
  const auto without = identify_series(dir, "arma11", {"--no-restarts"});
  EXPECT_EQ(without["best"]["p"], ref["best"]["p"]);
  EXPECT_EQ(without["best"]["q"], ref["best"]["q"]);
  EXPECT_EQ(without["best"]["trend"], ref["best"]["trend"]);
  EXPECT_EQ(with["best"]["p"], 3);
  EXPECT_EQ(with["best"]["q"], 3);
  EXPECT_EQ(with["best"]["trend"], "c");
  ASSERT_EQ(with["candidates"].size(), without["candidates"].size());
  int higher = 0;
  for (std::size_t i = 0; i < with["candidates"].size(); ++i) {
    const auto& a = with["candidates"][i];
    const auto& b = without["candidates"][i];
    const std::string won = b["start_won"];
    EXPECT_EQ(won.find("restart"), std::string::npos) << i << ": " << won;
    EXPECT_GE(a["llf"].get<double>(), b["llf"].get<double>()) << i;
    if (a["llf"].get<double>() > b["llf"].get<double>() + 1e-6) ++higher;
  }
  EXPECT_GT(higher, 0);
}

// The same series as raw float64 (what a logger writes) gives the same
// identification as its text, with --format or by the .f64 extension; a
// binary record of two interleaved channels gives its second channel by
// --column 2; text-only and binary-only options are refused with the option.
TEST(CliIdentify, BinaryRecordsByFormatOrExtensionGiveTheTextResult) {
  const auto& ref = reference()["series"]["arma11"];
  const auto x = ref["values"].get<std::vector<double>>();
  const driftflow::testing::ScratchDir dir("cli_binary");
  driftflow::testing::write_column(dir / "x.csv", x);
  auto write_binary = [](const std::filesystem::path& path, const std::vector<double>& v) {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(v.data()),
              static_cast<std::streamsize>(v.size() * sizeof(double)));
  };
  write_binary(dir / "x.raw", x);
  write_binary(dir / "x.f64", x);
  std::vector<double> two;
  for (double v : x) two.insert(two.end(), {-v, v});
  write_binary(dir / "two.f64", two);
  auto identify = [](std::vector<std::string> args) {
    args.insert(args.begin(), "identify");
    const auto r = driftflow::testing::run_cli(args, {.merge_stderr = false});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.exit_code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json();
  };
  const auto text = identify({(dir / "x.csv").string()});
  for (const auto& binary :
       {identify({(dir / "x.raw").string(), "--format", "f64"}),
        identify({(dir / "x.f64").string()}),
        identify({(dir / "two.f64").string(), "--channels", "2", "--column", "2"})}) {
    ASSERT_TRUE(binary.is_object());
    EXPECT_EQ(binary["n"], text["n"]);
    EXPECT_EQ(binary["best"], text["best"]);
    EXPECT_EQ(binary["adf"], text["adf"]);
  }
  const auto wrong = driftflow::testing::run_cli(
      {"identify", (dir / "x.f64").string(), "--channels", "2", "--column", "3"});
  EXPECT_EQ(wrong.exit_code, 2);
  EXPECT_NE(wrong.out.find("--column 3: a binary record of 2 channel(s) takes a channel number in "
                           "[1, 2]"),
            std::string::npos)
      << wrong.out;
  const auto text_channels =
      driftflow::testing::run_cli({"identify", (dir / "x.csv").string(), "--channels", "2"});
  EXPECT_EQ(text_channels.exit_code, 2);
  EXPECT_NE(text_channels.out.find("--channels applies to binary records"), std::string::npos)
      << text_channels.out;
  const auto bad =
      driftflow::testing::run_cli({"identify", (dir / "x.raw").string(), "--format", "f16"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.out.find("--format: expected csv, f32 or f64, got 'f16'"), std::string::npos)
      << bad.out;
}

}  // namespace
}  // namespace model_identifier::test
