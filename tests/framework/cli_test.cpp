// The driftflow command line: exit codes, verbs, passthrough, SIGTERM.
#include <gtest/gtest.h>
#include <signal.h>

#include <thread>

#include "test_support.hpp"

namespace driftflow {
namespace {

using Args = std::vector<std::string>;

testing::ProcessResult cli(const Args& args) { return testing::run_cli(args); }

// `args` with the test plugins on the path.
testing::ProcessResult cli_with_plugins(Args args) {
  args.insert(args.end(), {"--plugin-path", TEST_PLUGIN_DIR});
  return testing::run_cli(args);
}

std::string write_graph(const std::filesystem::path& dir, const std::string& text) {
  const auto path = dir / "g.pbtxt";
  testing::write_text(path, text);
  return path.string();
}

TEST(Cli, HelpVersionAndUnknownVerb) {
  EXPECT_EQ(cli({"--help"}).exit_code, 0);
  const auto version = cli({"--version"});
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_NE(version.out.find("driftflow "), std::string::npos);
  const auto unknown = cli({"frobnicate"});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.out.find("unknown verb 'frobnicate'"), std::string::npos);
  EXPECT_EQ(cli({}).exit_code, 2);
  for (const char* verb : {"run", "validate", "plugins", "dot"}) {
    const auto help = cli({verb, "--help"});
    EXPECT_EQ(help.exit_code, 0) << verb;
    EXPECT_NE(help.out.find("usage: driftflow " + std::string(verb)), std::string::npos)
        << help.out;
  }
  EXPECT_EQ(cli({"run", "--bogus-flag", "x"}).exit_code, 2);
  EXPECT_EQ(cli({"run"}).exit_code, 2) << "missing graph argument";
}

TEST(Cli, ExitCodesOfRun) {
  const testing::ScratchDir dir("cli_codes");
  const auto good = write_graph(dir, R"(
name: "g"
node { name: "src" plugin: "test_counter" output_stream: "a" }
node { name: "mid" plugin: "test_fault" input_stream: "a" output_stream: "b" }
node { name: "sink" plugin: "null_sink" input_stream: "b" })");
  const auto ok = cli_with_plugins({"run", good, "--out", dir.string()});
  EXPECT_EQ(ok.exit_code, 0) << ok.out;
  EXPECT_NE(ok.out.find("[sink] 1000 samples"), std::string::npos) << ok.out;

  const auto failing =
      cli_with_plugins({"run", good, "--set", "mid.fail_in=batch", "--out", dir.string()});
  EXPECT_EQ(failing.exit_code, 1) << failing.out;
  EXPECT_NE(failing.out.find("failed: node 'mid': injected fault"), std::string::npos)
      << failing.out;

  const auto bad_set = cli_with_plugins({"run", good, "--set", "mid.gain=abc"});
  EXPECT_EQ(bad_set.exit_code, 2) << bad_set.out;
  EXPECT_NE(bad_set.out.find("parameter 'gain' (double): expected double, got 'abc'"),
            std::string::npos)
      << bad_set.out;

  EXPECT_EQ(cli({"run", (dir / "missing.pbtxt").string()}).exit_code, 2);
  const auto syntax = write_graph(dir, "node { name: \"a\" \n plugin: }\n");
  const auto bad = cli({"run", syntax});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.out.find("g.pbtxt:2:"), std::string::npos) << bad.out;
}

TEST(Cli, ValidatePluginsAndDot) {
  const testing::ScratchDir dir("cli_verbs");
  const auto graph = write_graph(dir, R"(
name: "g"
node { name: "src" plugin: "test_counter" output_stream: "a" }
node { name: "sink" plugin: "null_sink" input_stream: "a" })");
  const auto valid = cli_with_plugins({"validate", graph});
  EXPECT_EQ(valid.exit_code, 0) << valid.out;
  EXPECT_NE(valid.out.find("ok (graph 'g', 2 nodes, 1 streams, 1 links)"), std::string::npos);

  const auto list = cli_with_plugins({"plugins"});
  EXPECT_EQ(list.exit_code, 0);
  EXPECT_NE(list.out.find("file_source"), std::string::npos) << list.out;
  EXPECT_NE(list.out.find("test_counter"), std::string::npos) << list.out;

  const auto one = cli({"plugins", "file_source"});
  EXPECT_EQ(one.exit_code, 0);
  EXPECT_NE(one.out.find("batch_size"), std::string::npos) << one.out;
  EXPECT_NE(one.out.find("default: \"1024\""), std::string::npos) << one.out;
  EXPECT_EQ(cli({"plugins", "no_such_plugin"}).exit_code, 2);

  const auto dot = cli_with_plugins({"dot", graph});
  EXPECT_EQ(dot.exit_code, 0);
  EXPECT_NE(dot.out.find("\"src\" -> \"sink\" [label=\"out -> a -> in\"]"), std::string::npos)
      << dot.out;
  // Graphviz's line break between node name and plugin, not a literal "\n".
  EXPECT_NE(dot.out.find("\"src\" [label=\"src\\n(test_counter)\"]"), std::string::npos) << dot.out;
  EXPECT_EQ(dot.out.find("\\\\n"), std::string::npos) << dot.out;
}

TEST(Cli, PassthroughGraphOutputEqualsItsInput) {
  const testing::ScratchDir dir("passthrough");
  std::vector<double> expected;
  for (int i = 0; i < 2500; ++i) expected.push_back(-9.80665 + 0.001 * ((i * 7919) % 1000) / 3.0);
  testing::write_column(dir / "in.csv", expected, "accel");
  const auto run = cli({"run", DRIFTFLOW_SOURCE_DIR "/graphs/passthrough.pbtxt", "--set",
                        "source.path=" + (dir / "in.csv").string(), "--out", dir.string()});
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const auto rows = testing::read_sink_csv(dir / "passthrough.csv");
  ASSERT_EQ(rows.size(), expected.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), 1u);
    EXPECT_EQ(rows[i][0], expected[i]) << "row " << i << " must round-trip exactly";
  }
}

TEST(Cli, SigtermMidRunStillLetsTheSinkWrite) {
  const testing::ScratchDir dir("sigterm");
  const auto graph = write_graph(dir, R"(
name: "g"
node { name: "src" plugin: "test_counter" output_stream: "a"
       param { key: "samples" value: "1000000000" } param { key: "sleep_ms" value: "2" } }
node { name: "sink" plugin: "csv_sink" input_stream: "a" param { key: "report_file" value: "a.csv" } })");
  testing::Child child = testing::spawn_cli(
      {"run", graph, "--plugin-path", TEST_PLUGIN_DIR, "--out", dir.string()}, dir / "run.log");
  // The sink has opened its file: the graph is running.
  ASSERT_TRUE(testing::wait_until([&] {
    return std::filesystem::exists(testing::staged_path(dir, "a.csv.tmp"));
  })) << testing::read_text(child.log);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ::kill(child.pid, SIGTERM);
  const auto status = testing::wait_status(child);
  ASSERT_EQ(status.signal, 0) << "ended by the signal instead of handling it";
  ASSERT_FALSE(status.timed_out) << testing::read_text(dir / "run.log");
  EXPECT_EQ(status.exit_code, 143);
  const auto rows = testing::read_sink_csv(dir / "a.csv");
  ASSERT_FALSE(rows.empty()) << "the sink wrote its result after the stop";
  for (std::size_t i = 0; i < rows.size(); ++i) ASSERT_EQ(rows[i][0], static_cast<double>(i));
}

}  // namespace
}  // namespace driftflow
