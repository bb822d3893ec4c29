// Non-finite output from finite input (docs/reliability.md, class
// "non-finite"): every stream is finite where it enters a graph, so a NaN
// or an infinity on a node's output is that node's arithmetic. The engine
// stops the run there, naming the node, the output and the sample; a
// port that declares non-finite values passes them; centering keeps a
// finite mean over values near the largest double; ar_kalman refuses
// variances whose Riccati step would overflow.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "reliability_cli.hpp"

namespace driftflow::reliability {
namespace {

const std::string kNanChain = R"(name: "nan_chain"
node { name: "src" plugin: "test_counter" output_stream: "a"
       param { key: "samples" value: "1000" } param { key: "batch_size" value: "64" } }
node { name: "mid" plugin: "test_nan" input_stream: "a" output_stream: "out:b"
       param { key: "at" value: "700" } }
node { name: "sink" plugin: "csv_sink" input_stream: "b" param { key: "report_file" value: "r.csv" } }
)";

TEST(NonFiniteCli, ANodeThatEmitsNanIsStoppedByNameWithTheSample) {
  const testing::ScratchDir dir("rel_nan_chain");
  const auto r = run_graph_text(dir, kNanChain);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(has(r,
                  "failed: node 'mid': output 'out' emitted NaN at sample 700, but every stream "
                  "is finite where it enters the graph"))
      << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "r.csv")) << "no result with a NaN row";
}

TEST(NonFiniteCli, AnOutputThatDeclaresNonFiniteValuesPassesThem) {
  const testing::ScratchDir dir("rel_nan_marked");
  std::string graph = kNanChain;
  graph.replace(graph.find("output_stream: \"out:b\""), 22, "output_stream: \"marked:b\"");
  const auto r = run_graph_text(dir, graph);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto rows = testing::read_sink_csv(dir / "out" / "r.csv");
  ASSERT_EQ(rows.size(), 1000u);
  EXPECT_TRUE(std::isnan(rows[700].at(0)));
  EXPECT_EQ(rows[699].at(0), 699.0);
  EXPECT_EQ(rows[701].at(0), 701.0);
}

std::string center_graph(const std::filesystem::path& input, const std::string& mode) {
  return R"(name: "huge"
node { name: "source" plugin: "file_source" output_stream: "raw"
  param { key: "path" value: ")" +
         input.string() + R"(" } param { key: "sample_rate_hz" value: "100" } }
node { name: "center" plugin: "centering" input_stream: "in:raw" output_stream: "out:centered"
  param { key: "mode" value: ")" +
         mode + R"(" } }
node { name: "sink" plugin: "csv_sink" input_stream: "centered" param { key: "report_file" value: "r.csv" } }
)";
}

TEST(NonFiniteCli, CenteringValuesNearTheLargestDoubleGivesTheirFiniteMean) {
  if (!plugin_built("centering")) GTEST_SKIP() << "centering not built in this tree";
  const testing::ScratchDir dir("rel_center_huge");
  // 3000 samples alternating 1.5e305 and 1.7e305: their sum (4.8e308)
  // overflows a double, their mean 1.6e305 and deviations +-1e304 do not.
  std::string text;
  for (int i = 0; i < 3000; ++i) text += i % 2 == 0 ? "1.5e305\n" : "1.7e305\n";
  testing::write_text(dir / "huge.csv", text);
  for (const std::string mode : {"all", "running"}) {
    SCOPED_TRACE(mode);
    const auto r = run_graph_text(dir, center_graph(dir / "huge.csv", mode));
    ASSERT_EQ(r.exit_code, 0) << r.out;
    const auto rows = testing::read_sink_csv(dir / "out" / "r.csv");
    ASSERT_EQ(rows.size(), 3000u);
    for (const auto& row : rows) ASSERT_TRUE(std::isfinite(row.at(0))) << r.out;
    const auto report = testing::read_json(dir / "out" / "centering.json");
    if (mode == "all") {
      EXPECT_NEAR(rows[0].at(0) / 1e304, -1.0, 1e-12);
      EXPECT_NEAR(rows[1].at(0) / 1e304, 1.0, 1e-12);
      EXPECT_NEAR(report["mean"][0].get<double>() / 1.6e305, 1.0, 1e-15) << report.dump();
    }
    EXPECT_TRUE(report["average_removed"][0].is_number()) << report.dump();
  }
}

TEST(NonFiniteCli, CenteringWhoseOutputWouldOverflowIsStoppedByName) {
  if (!plugin_built("centering")) GTEST_SKIP() << "centering not built in this tree";
  const testing::ScratchDir dir("rel_center_overflow");
  // Mean about -1.7e308; the one +1.7e308 minus it is beyond the largest double.
  std::string text;
  for (int i = 0; i < 999; ++i) text += "-1.7e308\n";
  text += "1.7e308\n";
  testing::write_text(dir / "edge.csv", text);
  const auto r = run_graph_text(dir, center_graph(dir / "edge.csv", "all"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(has(r, "failed: node 'center': output 'out' emitted +inf at sample 999")) << r.out;
}

TEST(NonFiniteCli, KalmanVariancesThatWouldOverflowAreRefusedAtValidation) {
  if (!plugin_built("ar_kalman")) GTEST_SKIP() << "ar_kalman not built in this tree";
  const testing::ScratchDir dir("rel_kalman_huge");
  testing::write_text(dir / "x.csv", "1\n2\n3\n4\n");
  const std::string graph = R"(name: "k"
node { name: "source" plugin: "file_source" output_stream: "raw"
  param { key: "path" value: ")" +
                            (dir / "x.csv").string() +
                            R"(" } param { key: "sample_rate_hz" value: "100" } }
node { name: "kalman" plugin: "ar_kalman" input_stream: "in:raw" output_stream: "out:f"
  param { key: "phi" value: "0.5" } param { key: "q" value: "1e308" } param { key: "r" value: "1e308" } }
node { name: "sink" plugin: "csv_sink" input_stream: "f" param { key: "report_file" value: "f.csv" } }
)";
  testing::write_text(dir / "k.pbtxt", graph);
  const auto r = cli_with_test_plugins({"validate", (dir / "k.pbtxt").string()});
  EXPECT_NE(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r, "node 'kalman'")) << r.out;
  EXPECT_TRUE(has(r, "'q'")) << r.out;
  EXPECT_TRUE(has(r, "1e+100")) << r.out;
}

}  // namespace
}  // namespace driftflow::reliability
