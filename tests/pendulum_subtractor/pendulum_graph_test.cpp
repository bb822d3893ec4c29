// End-to-end: the pendulum graphs through the driftflow CLI. The simulated
// graph knows the true motion; the real recording is used when present.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using driftflow::testing::read_json;
using driftflow::testing::ScratchDir;

// `driftflow run GRAPH --out OUT` from the source tree (the graphs name
// their inputs relative to it), with each of `sets` as --set.
driftflow::testing::ProcessResult run_graph(const std::string& graph, const fs::path& out,
                                            const std::vector<std::string>& sets = {}) {
  std::vector<std::string> args{"run",        graph,           "--out",
                                out.string(), "--plugin-path", DRIFTFLOW_PLUGIN_DIR};
  for (const auto& set : sets) args.insert(args.end(), {"--set", set});
  return driftflow::testing::run_cli(args, {.cwd = DRIFTFLOW_SOURCE_DIR});
}

TEST(PendulumGraph, SimulationFitsTruthAndFilteringReducesTheError) {
  const ScratchDir out("sim");
  const auto r = run_graph("graphs/pendulum_sim.pbtxt", out);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto fit = read_json(out / "pendulum.json");
  EXPECT_EQ(fit["status"], "fitted");
  EXPECT_TRUE(fit["convergence"]["converged"]);
  // Truth from the graph file: x0 3.0, alpha 0.085, omega 4.27, offset -0.3 (bias).
  EXPECT_NEAR(fit["parameters"]["omega"]["value"].get<double>(), 4.27, 4.27e-3);
  EXPECT_NEAR(fit["parameters"]["alpha"]["value"].get<double>(), 0.085, 0.02 * 0.085);
  EXPECT_NEAR(fit["parameters"]["x0"]["value"].get<double>(), 3.0, 0.03);
  EXPECT_NEAR(fit["parameters"]["offset"]["value"].get<double>(), -0.3, 0.02);

  const auto errors = read_json(out / "pendulum_errors.json");
  const double raw = errors["rms_error_raw"];
  const double filtered = errors["rms_error_filtered"];
  // Raw error = white (0.02) + AR(1) drift (0.02): RMS ~ 0.028 by construction.
  EXPECT_NEAR(raw, std::sqrt(0.02 * 0.02 + 0.02 * 0.02), 0.003);
  EXPECT_LT(filtered, 0.8 * raw);
  EXPECT_EQ(errors["samples"], 2500);
  EXPECT_TRUE(fs::exists(out / "pendulum.svg"));
  EXPECT_TRUE(fs::exists(out / "pendulum.csv"));
}

TEST(PendulumGraph, TooShortRecordIsRefusedWithAReport) {
  const ScratchDir out("short");
  const auto r =
      run_graph("graphs/pendulum_sim.pbtxt", out, {"measured.duration_s=2", "truth.duration_s=2"});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("fewer than two periods"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("pendulum"), std::string::npos);
  // A failed run publishes nothing; its report is among the files set aside.
  const auto report = read_json(out / "failed-run" / "pendulum.json");
  EXPECT_EQ(report["status"], "refused");
}

TEST(PendulumGraph, RealRecordingFitsTheFreeSwing) {
  const fs::path data =
      fs::path(DRIFTFLOW_SHARED_DATA_DIR) / "repoimu_pendulum_damped_test03_trial1_segment1.csv";
  if (!fs::exists(data)) GTEST_SKIP() << "real recording absent: " << data;
  const ScratchDir out("real");
  const auto r = run_graph("graphs/pendulum.pbtxt", out, {"source.path=" + data.string()});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto fit = read_json(out / "pendulum.json");
  EXPECT_TRUE(fit["convergence"]["converged"]);
  // The data README measures peaks every ~1.47 s and an envelope ~exp(-0.085 t)
  // by eye; the fit must land near both (the decay is not a clean exponential).
  EXPECT_NEAR(fit["period_s"].get<double>(), 1.48, 0.03);
  EXPECT_GT(fit["parameters"]["alpha"]["value"].get<double>(), 0.06);
  EXPECT_LT(fit["parameters"]["alpha"]["value"].get<double>(), 0.14);
  EXPECT_GT(fit["r_squared"].get<double>(), 0.9);
  EXPECT_TRUE(fs::exists(out / "pendulum.svg"));
}

TEST(PendulumGraph, RealRecordingReadAsUniformIsRefused) {
  const fs::path data =
      fs::path(DRIFTFLOW_SHARED_DATA_DIR) / "repoimu_pendulum_damped_test03_trial1_segment1.csv";
  if (!fs::exists(data)) GTEST_SKIP() << "real recording absent: " << data;
  // Checking the time column against a nominal rate (what a graph without
  // `resample` would have to assume) stops at the first uneven step.
  const ScratchDir out("uniform");
  const auto r = run_graph(
      "graphs/pendulum.pbtxt", out,
      {"source.path=" + data.string(), "source.time_column=1", "source.sample_rate_hz=166.7"});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("not uniformly sampled"), std::string::npos) << r.out;
}

TEST(PendulumGraph, FitWindowAndFixedParameters) {
  const ScratchDir out("window");
  const auto r =
      run_graph("graphs/pendulum_sim.pbtxt", out, {"pendulum.window_s=10", "pendulum.offset=-0.3"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto fit = read_json(out / "pendulum.json");
  EXPECT_EQ(fit["window"]["samples"], 1000);
  EXPECT_EQ(fit["parameters"]["offset"]["value"], -0.3);
  EXPECT_FALSE(fit["parameters"]["offset"]["fitted"]);
  EXPECT_NEAR(fit["parameters"]["omega"]["value"].get<double>(), 4.27, 4.27e-3);
  // Every sample still comes out, the ones after the window streamed through.
  EXPECT_EQ(read_json(out / "pendulum_errors.json")["samples"], 2500);
}

TEST(PendulumGraph, CombineRefusesMisalignedStreams) {
  const ScratchDir dir("misaligned");
  const auto graph = dir / "misaligned.pbtxt";
  driftflow::testing::write_text(graph, R"(name: "misaligned"
node { name: "a" plugin: "mems_sim_source" output_stream: "a"
       param { key: "duration_s" value: "2" } }
node { name: "b" plugin: "mems_sim_source" output_stream: "b"
       param { key: "duration_s" value: "2" } param { key: "sample_rate_hz" value: "50" } }
node { name: "add" plugin: "combine" input_stream: "a:a" input_stream: "b:b"
       output_stream: "out:sum" }
node { name: "sink" plugin: "null_sink" input_stream: "sum" }
)");
  const auto r = run_graph(graph.string(), dir / "out");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("not sample-aligned"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("50 Hz"), std::string::npos) << r.out;
}

TEST(PendulumGraph, AllParametersFixedReproducesTheSimulatorsPendulum) {
  // mems_sim_source evaluates the pendulum on its own (mems_sim.cpp); with
  // the true parameters fixed, our model must match it sample for sample:
  // this pins the time base t = index / rate and the phase convention.
  const ScratchDir out("fixed");
  const auto r = run_graph("graphs/pendulum_sim.pbtxt", out,
                           {"pendulum.x0=3", "pendulum.alpha=0.085", "pendulum.omega=4.27",
                            "pendulum.phase=0.6", "pendulum.offset=-0.3"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_LT(read_json(out / "pendulum_errors.json")["rms_error_model"].get<double>(), 1e-12);
  EXPECT_EQ(read_json(out / "pendulum.json")["status"], "fixed");
}

}  // namespace
