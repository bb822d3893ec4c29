#pragma once
// Small helpers of the reliability tests: run the CLI on a graph text and
// look for a line in what it printed.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace driftflow::reliability {

// `args` followed by the test plugins' folder on the plugin path.
inline testing::ProcessResult cli_with_test_plugins(std::vector<std::string> args) {
  args.insert(args.end(), {"--plugin-path", TEST_PLUGIN_DIR});
  return testing::run_cli(args);
}

// Writes `text` to DIR/NAME and runs `driftflow run` on it with the test
// plugins on the path and DIR/out as output folder, plus `extra` arguments.
inline testing::ProcessResult run_graph_text(const std::filesystem::path& dir,
                                             const std::string& text,
                                             const std::vector<std::string>& extra = {},
                                             const std::string& name = "g.pbtxt") {
  testing::write_text(dir / name, text);
  std::vector<std::string> args{"run", (dir / name).string(), "--out", (dir / "out").string()};
  args.insert(args.end(), extra.begin(), extra.end());
  return cli_with_test_plugins(args);
}

// Whether the plugin NAME was built in this tree (a DRIFTFLOW_ONLY build
// may leave it out; tests of its graphs skip then).
inline bool plugin_built(const std::string& name) {
  return std::filesystem::exists(std::string(DRIFTFLOW_PLUGIN_DIR) + "/" + name + ".so");
}

// `samples` float32 values 1.5, a raw f32 record file_source reads.
inline void write_constant_f32(const std::filesystem::path& path, std::size_t samples) {
  const std::vector<float> values(samples, 1.5f);
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(values.data()),
            static_cast<std::streamsize>(values.size() * sizeof(float)));
}

inline bool has(const testing::ProcessResult& r, const std::string& text) {
  return r.out.find(text) != std::string::npos;
}

// DIR/g.pbtxt holding `graph` is refused by `validate` and by `run`, both
// with exit code 2 and a line `expected` after "DIR/g.pbtxt:"; the run
// publishes nothing.
inline void expect_refused_at_validation(const std::filesystem::path& dir, const std::string& graph,
                                         const std::string& expected) {
  testing::write_text(dir / "g.pbtxt", graph);
  const std::string line = (dir / "g.pbtxt").string() + ":" + expected;
  const auto validated = cli_with_test_plugins({"validate", (dir / "g.pbtxt").string()});
  EXPECT_EQ(validated.exit_code, 2) << validated.out;
  EXPECT_TRUE(has(validated, line)) << validated.out;
  const auto ran = run_graph_text(dir, graph);
  EXPECT_EQ(ran.exit_code, 2) << ran.out;
  EXPECT_TRUE(has(ran, line)) << ran.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "run.json")) << "nothing is published";
}

// file_source reading `input` (`format`, 100 Hz) into csv_sink's r.csv.
inline std::string file_to_csv(const std::filesystem::path& input,
                               const std::string& format = "csv") {
  return R"(name: "rec"
node { name: "source" plugin: "file_source" output_stream: "raw"
  param { key: "path" value: ")" +
         input.string() + R"(" } param { key: "format" value: ")" + format + R"(" }
  param { key: "sample_rate_hz" value: "100" } }
node { name: "sink" plugin: "csv_sink" input_stream: "raw" param { key: "report_file" value: "r.csv" } }
)";
}

}  // namespace driftflow::reliability
