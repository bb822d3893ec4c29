// The model port contract through a graph: whatever ARMA(p,q) the
// identifier sends, ar_kalman filters with it (an AR(0) white state, or the
// AR part with the MA terms noted) and the graph ends with its results.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using driftflow::testing::read_json;
using driftflow::testing::ScratchDir;

std::string graph(const fs::path& csv, int max_p, int max_q) {
  return R"(name: "model_port"
node { name: "source" plugin: "file_source" output_stream: "z"
  param { key: "path" value: ")" +
         csv.string() + R"(" } param { key: "sample_rate_hz" value: "100" } }
node { name: "identify" plugin: "model_identifier" input_stream: "in:z"
  output_stream: "out:identified" output_stream: "model:model"
  param { key: "max_p" value: ")" +
         std::to_string(max_p) + R"(" } param { key: "max_q" value: ")" + std::to_string(max_q) +
         R"(" } }
node { name: "kalman" plugin: "ar_kalman" input_stream: "in:identified"
  input_stream: "model:model" output_stream: "out:filtered" }
node { name: "csv" plugin: "csv_sink" input_stream: "filtered"
  param { key: "report_file" value: "filtered.csv" } }
)";
}

driftflow::testing::ProcessResult run(const ScratchDir& dir, const std::vector<double>& z,
                                      int max_p, int max_q) {
  driftflow::testing::write_column(dir / "z.csv", z);
  driftflow::testing::write_text(dir / "graph.pbtxt", graph(dir / "z.csv", max_p, max_q));
  return driftflow::testing::run_cli({"run", (dir / "graph.pbtxt").string(), "--plugin-path",
                                      DRIFTFLOW_PLUGIN_DIR, "--out", (dir / "out").string()});
}

TEST(ModelPortGraph, AnMaModelIsFilteredAsAWhiteStateWithANote) {
  // MA(1), theta = 0.6: the identifier's ARMA(0,1) has no AR part.
  std::mt19937_64 rng(21);
  std::normal_distribution<double> e(0.0, 1.0);
  std::vector<double> z(3000);
  double last = e(rng);
  for (double& v : z) {
    const double now = e(rng);
    v = now + 0.6 * last;
    last = now;
  }
  const ScratchDir dir("ma_model");
  const auto r = run(dir, z, 0, 1);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto id = read_json(dir / "out/identify.json");
  ASSERT_EQ(id["best"]["p"], 0);
  ASSERT_EQ(id["best"]["q"], 1);
  const auto k = read_json(dir / "out/kalman.json");
  EXPECT_EQ(k["model_received"]["form"], "ARMA(0,1): AR part AR(0), white state");
  EXPECT_TRUE(k["phi"].empty());
  ASSERT_TRUE(k.contains("notes"));
  EXPECT_NE(k["notes"][0].get<std::string>().find("MA terms"), std::string::npos) << k["notes"];
  // r = 0 (not identifiable): the white-state filter passes z through.
  EXPECT_EQ(k["gain_k"][0].get<double>(), 1.0);
  const auto out = driftflow::testing::read_sink_samples(dir / "out/filtered.csv");
  ASSERT_EQ(out.size(), z.size());
  for (std::size_t i = 0; i < z.size(); i += 7) ASSERT_EQ(out[i].value, z[i]) << i;
}

TEST(ModelPortGraph, Arma11IsFilteredWithTheArPlusNoiseModelOfItsNoiseSplit) {
  // AR(1) + white measurement noise is an ARMA(1,1); the identifier fits
  // that state model by exact likelihood and sends its phi, q and r.
  std::mt19937_64 rng(22);
  std::normal_distribution<double> w(0.0, 0.6), v(0.0, 1.0);
  std::vector<double> z(3000);
  double x = 0;
  for (double& s : z) {
    x = 0.8 * x + w(rng);
    s = x + v(rng);
  }
  const ScratchDir dir("arma11_model");
  const auto r = run(dir, z, 1, 1);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto id = read_json(dir / "out/identify.json");
  ASSERT_EQ(id["best"]["p"], 1);
  ASSERT_EQ(id["best"]["q"], 1);
  const auto& split = id["noise_split"];
  ASSERT_EQ(split["source"], "ar_noise_ml");
  ASSERT_TRUE(split["identifiable"].get<bool>()) << split;
  // The simulated phi 0.8, q 0.36, r 1 within three standard errors.
  const auto& se = split["std_errors"];
  EXPECT_NEAR(split["state_ar"][0].get<double>(), 0.8, 3 * se["state_ar"][0].get<double>());
  EXPECT_NEAR(split["process_variance"].get<double>(), 0.36,
              3 * se["process_variance"].get<double>());
  EXPECT_NEAR(split["measurement_variance"].get<double>(), 1.0,
              3 * se["measurement_variance"].get<double>());
  const auto k = read_json(dir / "out/kalman.json");
  EXPECT_EQ(k["model_received"]["form"], "AR(1) + measurement noise");
  EXPECT_EQ(k["source"]["q"], "model");
  EXPECT_EQ(k["source"]["r"], "model");
  EXPECT_DOUBLE_EQ(k["q"].get<double>(), split["process_variance"].get<double>());
  EXPECT_DOUBLE_EQ(k["r"].get<double>(), split["measurement_variance"].get<double>());
  EXPECT_DOUBLE_EQ(k["phi"][0].get<double>(), split["state_ar"][0].get<double>());
  ASSERT_TRUE(k.contains("notes"));
  EXPECT_NE(k["notes"][0].get<std::string>().find("exact likelihood"), std::string::npos)
      << k["notes"];
}

}  // namespace
