// Records that cannot be processed, through `driftflow run`: non-finite
// samples, zero-length files, a missing file, a constant record. Each stops
// the graph with exit code 1, the node and the file (and line) named.
// Malformed rows, torn binary files, non-uniform time: tests/file_source/
// file_source_test.cpp.
#include <cmath>
#include <cstring>

#include "reliability_cli.hpp"

namespace driftflow::reliability {
namespace {

void write_f32(const std::filesystem::path& path, const std::vector<float>& values) {
  std::string bytes(values.size() * sizeof(float), '\0');
  std::memcpy(bytes.data(), values.data(), bytes.size());  // little-endian host
  testing::write_text(path, bytes);
}

TEST(BadRecordCli, NanAndInfInACsvAreRefusedWithTheLine) {
  const testing::ScratchDir dir("rel_nan_csv");
  testing::write_text(dir / "nan.csv", "1\n2\nnan\n3\n");
  const auto r = run_graph_text(dir, file_to_csv(dir / "nan.csv", "csv"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(has(r, "failed: node 'source': " + (dir / "nan.csv").string() +
                         ":3: field 1 is not finite (nan)"))
      << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "r.csv")) << "no result from a bad record";

  testing::write_text(dir / "inf.csv", "1\n-inf\n");
  const auto inf = run_graph_text(dir, file_to_csv(dir / "inf.csv", "csv"));
  EXPECT_EQ(inf.exit_code, 1) << inf.out;
  EXPECT_TRUE(has(inf, (dir / "inf.csv").string() + ":2: field 1 is not finite (-inf)")) << inf.out;
}

TEST(BadRecordCli, NanAndInfInAnF32FileAreRefusedWithTheSample) {
  const testing::ScratchDir dir("rel_nan_f32");
  write_f32(dir / "bad.f32", {1.0f, 2.0f, std::nanf(""), INFINITY, 3.0f});
  const auto r = run_graph_text(dir, file_to_csv(dir / "bad.f32", "f32"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(has(r, "failed: node 'source': " + (dir / "bad.f32").string() +
                         ": sample 2 (from 0), channel 1 of 1 (byte 8) is not finite"))
      << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "r.csv"));
}

TEST(BadRecordCli, ZeroLengthRecordIsAnErrorUnlessAllowed) {
  const testing::ScratchDir dir("rel_zero_length");
  for (const std::string format : {"f32", "csv"}) {
    const auto file = dir / ("empty." + format);
    testing::write_text(file, "");
    const auto r = run_graph_text(dir, file_to_csv(file, format));
    EXPECT_EQ(r.exit_code, 1) << format << ": " << r.out;
    EXPECT_TRUE(has(r, "failed: node 'source': " + file.string() +
                           ": no samples (empty file or header only); set allow_empty: true if "
                           "that is expected"))
        << r.out;
  }
}

TEST(BadRecordCli, MissingRecordIsNamedBeforeAnyThreadStarts) {
  const testing::ScratchDir dir("rel_missing_record");
  const auto r = run_graph_text(dir, file_to_csv(dir / "absent.csv", "csv"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(has(r, "failed: node 'source': cannot create node: " + (dir / "absent.csv").string() +
                         ": cannot open file: No such file or directory"))
      << r.out;
  // A folder given as the record opens as an empty stream: named for what it is.
  const auto folder = run_graph_text(dir, file_to_csv(dir, "csv"));
  EXPECT_EQ(folder.exit_code, 1) << folder.out;
  EXPECT_TRUE(has(folder, "failed: node 'source': cannot create node: " + dir.path().string() +
                              ": is a folder, not a record"))
      << folder.out;
}

TEST(BadRecordCli, ConstantRecordPassesUnchangedThroughFileSourceAndSink) {
  const testing::ScratchDir dir("rel_constant_plain");
  std::string text;
  for (int i = 0; i < 3000; ++i) text += "-9.8\n";
  testing::write_text(dir / "const.csv", text);
  const auto r = run_graph_text(dir, file_to_csv(dir / "const.csv", "csv"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto rows = testing::read_sink_csv(dir / "out" / "r.csv");
  ASSERT_EQ(rows.size(), 3000u);
  for (const auto& row : rows) ASSERT_EQ(row, std::vector<double>{-9.8});
}

TEST(BadRecordCli, ConstantRecordStopsTheKalmanFilterWithTheReason) {
  if (!plugin_built("centering") || !plugin_built("ar_kalman")) {
    GTEST_SKIP() << "centering / ar_kalman not built in this tree";
  }
  const testing::ScratchDir dir("rel_constant_chain");
  std::string text;
  for (int i = 0; i < 5000; ++i) text += "-9.8\n";
  testing::write_text(dir / "const.csv", text);
  const std::string graph = R"(name: "chain"
node { name: "source" plugin: "file_source" output_stream: "raw"
  param { key: "path" value: ")" +
                            (dir / "const.csv").string() +
                            R"(" } param { key: "sample_rate_hz" value: "100" } }
node { name: "center" plugin: "centering" input_stream: "in:raw" output_stream: "out:centered" }
node { name: "kalman" plugin: "ar_kalman" input_stream: "in:centered" output_stream: "out:filtered" }
node { name: "sink" plugin: "csv_sink" input_stream: "filtered" param { key: "report_file" value: "f.csv" } }
)";
  const auto r = run_graph_text(dir, graph);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  // An estimate of q and r from a record without variance would be 0/0.
  EXPECT_TRUE(has(r,
                  "failed: node 'kalman': channel 0: the data are constant (variance 0); give q "
                  "and r"))
      << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "f.csv"));
  EXPECT_FALSE(has(r, "nan")) << r.out;
}

}  // namespace
}  // namespace driftflow::reliability
