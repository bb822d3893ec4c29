// End to end through the driftflow CLI: the bundled static_drift graph, and
// the errors the three plugins give on bad input (exit code 1, message naming
// the node and the parameter).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "kalman_filter.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using driftflow::testing::read_csv;
using driftflow::testing::read_json;

// The graphs name their inputs relative to the source tree.
driftflow::testing::ProcessResult cli(std::vector<std::string> args) {
  args.insert(args.end(), {"--plugin-path", DRIFTFLOW_PLUGIN_DIR});
  return driftflow::testing::run_cli(args, {.cwd = DRIFTFLOW_SOURCE_DIR});
}

TEST(StaticDriftGraph, RunsOnTheBundledRecordAndFiltersWithTheReportedModel) {
  const driftflow::testing::ScratchDir dir("static_drift");
  const auto r = cli({"run", "graphs/static_drift.pbtxt", "--out", dir.string()});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto data =
      read_csv(fs::path(DRIFTFLOW_SOURCE_DIR) / "data/static_sim_100hz.csv").column(0);
  ASSERT_EQ(data.size(), 12000u);
  long double sum = 0;
  for (double x : data) sum += x;
  const double mean = static_cast<double>(sum / data.size());

  const auto centering = read_json(dir / "centering.json");
  EXPECT_EQ(centering["mode"], "all");
  EXPECT_NEAR(centering["mean"][0].get<double>(), mean, 1e-13);

  // kalman.json: phi from the identifier's model (the AR(1) maximum
  // likelihood value, which for n = 12000 agrees with the least-squares
  // sum(z_i z_i+1) / sum(z_i^2) computed here to O(1/n)), q and r estimated;
  // the filtered CSV equals the core filter run with those values.
  const auto k = read_json(dir / "kalman.json");
  EXPECT_EQ(k["source"]["phi"], "model");
  EXPECT_EQ(k["source"]["q"], "estimated");
  const ar_kalman::ArModel m{
      {k["phi"][0].get<double>()}, k["q"].get<double>(), k["r"].get<double>()};
  std::vector<double> z(data.size()), want(data.size());
  for (std::size_t i = 0; i < z.size(); ++i) z[i] = data[i] - centering["mean"][0].get<double>();
  long double lag1 = 0, lag0 = 0;
  for (std::size_t i = 0; i + 1 < z.size(); ++i) lag1 += z[i] * z[i + 1];
  for (double v : z) lag0 += v * v;
  EXPECT_NEAR(m.phi[0], static_cast<double>(lag1 / lag0), 1e-3);
  ar_kalman::make_filter(m, {})->run(z, want, {}, z.size(), 1, 0);
  const auto got = read_csv(dir / "filtered.csv").column(2);
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); i += 97) EXPECT_NEAR(got[i], want[i], 1e-15) << i;
  EXPECT_TRUE(fs::exists(dir / "allan.json"));
}

TEST(StaticDriftGraph, BadParametersStopTheGraphWithTheirName) {
  const driftflow::testing::ScratchDir dir("bad");
  const auto run_sim = [&](std::vector<std::string> sets) {
    std::vector<std::string> args{"run", "graphs/static_drift_sim.pbtxt", "--out", dir.string()};
    for (auto& set : sets) args.insert(args.end(), {"--set", std::move(set)});
    return cli(args);
  };
  auto r = run_sim({"source.samples=100"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("'samples' or 'duration_s'"), std::string::npos) << r.out;

  r = run_sim({"source.bi_sigma=0.1"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("bi_tau_s"), std::string::npos) << r.out;

  r = run_sim({"center.mode=fixed"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("'value'"), std::string::npos) << r.out;

  // White data (no AR part at all) cannot give q and r apart.
  r = run_sim({"source.ar_sigma=0", "source.bi_sigma=0,0", "source.rate_random_walk=0",
               "source.quantization_step=0", "kalman.phi=0"});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("kalman"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cannot be separated"), std::string::npos) << r.out;
}

}  // namespace

namespace {

// The real static record (RepoIMU T-stick, 100 Hz like the study's) through
// the same graph. The record has no licence to redistribute, so it is read
// from ../shared/data and the test is skipped where that folder is absent.
TEST(StaticDriftGraph, RunsOnTheRealTStickRecord) {
  const fs::path record = fs::path(DRIFTFLOW_SHARED_DATA_DIR) / "repoimu_tstick_static_100hz.csv";
  if (!fs::exists(record)) {
    GTEST_SKIP() << record << " is absent (real recordings are not part of the repository)";
  }
  const driftflow::testing::ScratchDir dir("static_drift_tstick");
  const auto r =
      cli({"run", "graphs/static_drift.pbtxt", "--set", "source.path=" + record.string(), "--set",
           "source.skip_lines=2", "--set", "source.columns=8", "--out", dir.string()});
  ASSERT_EQ(r.exit_code, 0) << r.out;

  // The removed mean equals the mean of column 8 computed here.
  const auto column = read_csv(record, {.delimiter = ';', .header_lines = 2}).column(7);
  long double sum = 0;
  for (double x : column) sum += x;
  const std::size_t n = column.size();
  ASSERT_EQ(n, 18154u);
  EXPECT_NEAR(read_json(dir / "centering.json")["mean"][0].get<double>(),
              static_cast<double>(sum / n), 1e-12);

  // A static record is stationary in every ADF form (statsmodels gives
  // p < 1e-20 on it; tests/fixtures/model_identifier).
  const auto id = read_json(dir / "identify.json");
  ASSERT_EQ(id["adf"].size(), 3u);
  for (const auto& adf : id["adf"]) EXPECT_LT(adf["pvalue"].get<double>(), 0.01) << adf;

  // The raw Allan curve equals the independent numpy reference of this
  // column (tests/fixtures/allan_sink/make_reference.py) at every octave tau.
  const auto ref =
      read_json(fs::path(DRIFTFLOW_FIXTURE_DIR) / "allan_sink/tstick_reference.json")["octave"];
  const auto allan = read_json(dir / "allan.json");
  const auto& raw = allan["streams"][0];
  ASSERT_EQ(raw["label"], "raw");
  ASSERT_EQ(raw["adev"].size(), ref.size());
  for (std::size_t i = 0; i < ref.size(); ++i) {
    EXPECT_NEAR(raw["adev"][i].get<double>(), ref[i]["adev"].get<double>(),
                1e-9 * ref[i]["adev"].get<double>())
        << "tau " << ref[i]["tau"];
  }
}

}  // namespace
