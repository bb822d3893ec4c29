// Graph files that cannot run, through `driftflow run`: exit code 2 and a
// message naming file:line:column (or the file) before any node starts.
// The validator's own cases (unknown plugin/parameter, types, ranges,
// wiring, cycles) are in tests/framework/graph_validation_test.cpp.
#include "reliability_cli.hpp"

namespace driftflow::reliability {
namespace {

const std::string kCounterAndSink = R"(
node { name: "s" plugin: "test_counter" output_stream: "a" }
node { name: "k" plugin: "null_sink" input_stream: "a" }
)";

TEST(BadGraphCli, EmptyFileHasNoNodes) {
  const testing::ScratchDir dir("rel_empty_graph");
  const auto r = run_graph_text(dir, "", {}, "empty.pbtxt");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r, "empty.pbtxt: graph has no nodes")) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "out")) << "nothing ran";
}

TEST(BadGraphCli, BinaryGarbageIsASyntaxErrorAtLineOne) {
  const testing::ScratchDir dir("rel_garbage_graph");
  std::string garbage;
  for (int i = 0; i < 256; ++i) garbage += static_cast<char>((i * 167 + 13) & 0xFF);
  const auto r = run_graph_text(dir, garbage, {}, "garbage.pbtxt");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r, "garbage.pbtxt:1:")) << r.out;
  EXPECT_TRUE(has(r, "syntax error")) << r.out;
}

TEST(BadGraphCli, UnknownTopLevelFieldNamesLineAndField) {
  const testing::ScratchDir dir("rel_unknown_field");
  const auto r = run_graph_text(dir, "name: \"x\"\n" + kCounterAndSink + "bogus_field: 3\n");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r,
                  "g.pbtxt:5:12: syntax error: Message type \"driftflow.graph.Graph\" has no "
                  "field named \"bogus_field\"."))
      << r.out;
}

TEST(BadGraphCli, UnterminatedBlockIsASyntaxError) {
  const testing::ScratchDir dir("rel_unterminated");
  const auto r = run_graph_text(dir, "name: \"x\"\nnode { name: \"s\" plugin: \"test_counter\"\n");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r, "g.pbtxt:3:1: syntax error")) << r.out;
}

TEST(BadGraphCli, NodeWithoutPluginOrName) {
  const testing::ScratchDir dir("rel_node_fields");
  const auto no_plugin = run_graph_text(dir, "node { name: \"a\" }\n");
  EXPECT_EQ(no_plugin.exit_code, 2) << no_plugin.out;
  EXPECT_TRUE(has(no_plugin, "g.pbtxt:1:1: node 'a': unknown plugin ''")) << no_plugin.out;
  const auto no_name =
      run_graph_text(dir, "node { plugin: \"null_sink\" input_stream: \"a\" }\n" +
                              std::string("node { name: \"s\" plugin: \"test_counter\" "
                                          "output_stream: \"a\" }\n"));
  EXPECT_EQ(no_name.exit_code, 2) << no_name.out;
  EXPECT_TRUE(has(no_name, "g.pbtxt:1:1: node without a name (plugin null_sink)")) << no_name.out;
}

TEST(BadGraphCli, WrongParameterTypesAreAllReportedWithTheirColumn) {
  const testing::ScratchDir dir("rel_param_types");
  const auto r = run_graph_text(dir, R"(name: "x"
node { name: "s" plugin: "test_counter" output_stream: "a" }
node { name: "k" plugin: "test_fault" input_stream: "a" output_stream: "b" param { key: "taps" value: "1,x,3" } param { key: "after" value: "2.5" } }
node { name: "z" plugin: "null_sink" input_stream: "b" param { key: "quiet" value: "maybe" } }
)");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r,
                  "g.pbtxt:3:76: node 'k': parameter 'taps' (list<double>): expected a "
                  "comma-separated list of doubles, got '1,x,3'"))
      << r.out;
  EXPECT_TRUE(has(r, "g.pbtxt:3:113: node 'k': parameter 'after' (int): expected int, got '2.5'"))
      << r.out;
  EXPECT_TRUE(has(r, "node 'z': parameter 'quiet' (bool): expected bool (true/false), got 'maybe'"))
      << r.out;
}

TEST(BadGraphCli, MissingGraphFileIsNamed) {
  const testing::ScratchDir dir("rel_missing_graph");
  const auto r = testing::run_cli({"run", (dir / "nope.pbtxt").string()});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r, (dir / "nope.pbtxt").string() + ": cannot open graph file")) << r.out;
}

TEST(BadGraphCli, BadNetworkEndpointIsFoundAtValidationWithItsLine) {
  const testing::ScratchDir dir("rel_bad_endpoint");
  const auto r = run_graph_text(
      dir, "name: \"x\"\n" + kCounterAndSink + "network { stream: \"a\" endpoint: \"udp://x\" }\n");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r,
                  "g.pbtxt:5:1: network stream 'a': endpoint 'udp://x' must start with tcp:// or "
                  "ipc://"))
      << r.out;
  EXPECT_FALSE(has(r, "samples in")) << "the sink must not have run: " << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "out")) << "nothing ran";
}

// Numbers of a binding that would wrap where they are narrowed for ZeroMQ
// (int milliseconds), or are not numbers, are refused at validation.
TEST(BadGraphCli, NetworkTimesThatWouldWrapAreRefusedAtValidation) {
  const testing::ScratchDir dir("rel_bad_binding_numbers");
  const std::string binding =
      "network { stream: \"a\" endpoint: \"tcp://127.0.0.1:5\" insecure: true";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {" heartbeat_ms: 1000000000 }",
       "g.pbtxt:5:1: network stream 'a': heartbeat_ms 1000000000 is more than 2000000 (the peer is "
       "declared dead after 3 heartbeats; ZeroMQ's limit)"},
      {" drain_timeout_ms: 4000000000 }",
       "g.pbtxt:5:1: network stream 'a': drain_timeout_ms 4000000000 is more than 86400000 (a "
       "day)"},
      {" replay_seconds: nan }",
       "g.pbtxt:5:1: network stream 'a': replay_seconds must be positive and finite"},
  };
  for (const auto& [fields, expected] : cases) {
    testing::write_text(dir / "g.pbtxt",
                        "name: \"x\"\n" + kCounterAndSink + binding + fields + "\n");
    const auto r = cli_with_test_plugins({"validate", (dir / "g.pbtxt").string()});
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_TRUE(has(r, expected)) << r.out;
  }
}

// `validate` finds the same problems as `run`, each with its line.
TEST(BadGraphCli, ValidateNamesEveryBadNetworkBinding) {
  const testing::ScratchDir dir("rel_bad_bindings");
  testing::write_text(dir / "g.pbtxt",
                      "name: \"x\"\n" + kCounterAndSink +
                          "network { stream: \"a\" endpoint: \"tcp://127.0.0.1:5\" insecure: true"
                          " state_file: \"pos\" }\n"
                          "network { stream: \"nobody\" endpoint: \"tcp://127.0.0.1:6\" }\n"
                          "network { stream: \"a\" endpoint: \"tcp://127.0.0.1:7\" }\n");
  const auto r = cli_with_test_plugins({"validate", (dir / "g.pbtxt").string()});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r, "g.pbtxt:5:1: network stream 'a': state_file is for input streams")) << r.out;
  EXPECT_TRUE(
      has(r, "g.pbtxt:6:1: network binding of stream 'nobody': no node produces or reads it"))
      << r.out;
  EXPECT_TRUE(has(r, "g.pbtxt:7:1: stream 'a' is bound twice")) << r.out;
}

}  // namespace
}  // namespace driftflow::reliability
