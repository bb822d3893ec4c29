// Every class of graph error is caught before anything runs, with a message
// that says where and what.
#include <gtest/gtest.h>

#include "graph/graph_model.hpp"
#include "test_support.hpp"

namespace driftflow {
namespace {

std::string error_of(const std::string& text) {
  try {
    resolve_graph(parse_graph_text(text, "g.pbtxt"), testing::test_registry());
  } catch (const GraphError& e) {
    return e.what();
  }
  return "";
}

const char* kChain = R"(
name: "chain"
node { name: "src" plugin: "test_counter" output_stream: "a" }
node { name: "mid" plugin: "test_fault" input_stream: "a" output_stream: "b" }
node { name: "sink" plugin: "null_sink" input_stream: "b" }
)";

TEST(GraphValidation, AGoodGraphResolvesInTopologicalOrder) {
  const auto graph = resolve_graph(parse_graph_text(kChain, "g.pbtxt"), testing::test_registry());
  ASSERT_EQ(graph.topological_order.size(), 3u);
  EXPECT_EQ(graph.nodes[graph.topological_order[0]].name, "src");
  EXPECT_EQ(graph.nodes[graph.topological_order[2]].name, "sink");
  EXPECT_EQ(graph.streams.at("a").consumers.size(), 1u);
}

TEST(GraphValidation, SyntaxErrorHasFileLineColumn) {
  const std::string text = "name: \"x\"\nnode {\n  name: \"a\"\n  plugn: \"b\"\n}\n";
  try {
    parse_graph_text(text, "g.pbtxt");
    FAIL();
  } catch (const GraphError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("g.pbtxt:4:8: syntax error:", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("plugn"), std::string::npos) << e.what();
  }
  // At the end of the text protobuf has no token to name: the end is said.
  try {
    parse_graph_text("node { name: \"a\"\n", "g.pbtxt");
    FAIL();
  } catch (const GraphError& e) {
    EXPECT_NE(std::string(e.what()).find("got: the end of the file (a '{' not closed?)"),
              std::string::npos)
        << e.what();
  }
}

TEST(GraphValidation, UnknownPluginListsCloseNames) {
  const auto e = error_of(R"(node { name: "s" plugin: "file_sorce" output_stream: "a" })");
  EXPECT_NE(e.find("g.pbtxt:1:1: node 's': unknown plugin 'file_sorce', did you mean "
                   "'file_source'?"),
            std::string::npos)
      << e;
}

TEST(GraphValidation, UnknownParameterNamesNodeAndSuggests) {
  const auto e = error_of(R"(
node { name: "src" plugin: "test_counter" output_stream: "a" param { key: "sampels" value: "3" } }
node { name: "sink" plugin: "null_sink" input_stream: "a" })");
  EXPECT_NE(e.find("g.pbtxt:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("node 'src': unknown parameter 'sampels' for plugin test_counter, did you "
                   "mean 'samples'?"),
            std::string::npos)
      << e;
}

TEST(GraphValidation, WrongTypeSaysExpectedAndGot) {
  const auto e = error_of(R"(
node { name: "src" plugin: "test_counter" output_stream: "a" param { key: "samples" value: "ten" } }
node { name: "sink" plugin: "null_sink" input_stream: "a" })");
  EXPECT_NE(e.find("node 'src': parameter 'samples' (int): expected int, got 'ten'"),
            std::string::npos)
      << e;
}

TEST(GraphValidation, OutOfRangeAndBadChoice) {
  const auto e = error_of(R"(
node { name: "src" plugin: "test_counter" output_stream: "a" }
node { name: "mid" plugin: "test_fault" input_stream: "a" output_stream: "b"
       param { key: "gain" value: "20" } param { key: "fail_in" value: "nowhere" }
       param { key: "taps" value: "1, two" } }
node { name: "sink" plugin: "null_sink" input_stream: "b" })");
  EXPECT_NE(e.find("node 'mid': parameter 'gain' (double): expected a value in [0, 10], got 20"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("parameter 'fail_in' (string): expected one of "
                   "none|constructor|batch|finish, got 'nowhere'"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("parameter 'taps' (list<double>): expected a comma-separated list"),
            std::string::npos)
      << e;
}

TEST(GraphValidation, RequiredParameterMissing) {
  const auto e = error_of(R"(
node { name: "src" plugin: "file_source" output_stream: "a" }
node { name: "sink" plugin: "null_sink" input_stream: "a" })");
  EXPECT_NE(e.find("node 'src': required parameter 'path' of plugin file_source is not given"),
            std::string::npos)
      << e;
}

TEST(GraphValidation, RequiredInputNotConnected) {
  const auto e = error_of(R"(
node { name: "src" plugin: "test_counter" output_stream: "a" }
node { name: "sink" plugin: "null_sink" })");
  EXPECT_NE(e.find("node 'sink': required input 'in' (Batch) is not connected"), std::string::npos)
      << e;
}

TEST(GraphValidation, InputFromAStreamNobodyProduces) {
  const auto e = error_of(R"(node { name: "sink" plugin: "null_sink" input_stream: "ghost" })");
  EXPECT_NE(e.find("node 'sink': input 'in' reads stream 'ghost', which no node produces"),
            std::string::npos)
      << e;
}

TEST(GraphValidation, InputFedByTwoOutputs) {
  const auto e = error_of(R"(
node { name: "one" plugin: "test_counter" output_stream: "a" }
node { name: "two" plugin: "test_counter" output_stream: "a" }
node { name: "sink" plugin: "null_sink" input_stream: "a" })");
  EXPECT_NE(e.find("stream 'a' is produced by two outputs: one.out and two.out"), std::string::npos)
      << e;
}

TEST(GraphValidation, MessageKindMismatch) {
  const auto e = error_of(R"(
node { name: "m" plugin: "test_model_source" output_stream: "model" }
node { name: "sink" plugin: "null_sink" input_stream: "model" })");
  EXPECT_NE(e.find("node 'sink': input 'in' expects Batch but stream 'model' from m.model "
                   "carries ModelUpdate"),
            std::string::npos)
      << e;
}

TEST(GraphValidation, Cycle) {
  const auto e = error_of(R"(
node { name: "a" plugin: "test_fault" input_stream: "y" output_stream: "x" }
node { name: "b" plugin: "test_fault" input_stream: "x" output_stream: "y" })");
  EXPECT_NE(e.find("graph has a cycle through nodes: a, b"), std::string::npos) << e;
  // A node downstream of the cycle is not on it (before: listed too).
  const auto downstream = error_of(R"(
node { name: "a" plugin: "test_fault" input_stream: "y" output_stream: "x" }
node { name: "b" plugin: "test_fault" input_stream: "x" output_stream: "y" }
node { name: "c" plugin: "test_fault" input_stream: "x" output_stream: "z" }
node { name: "k" plugin: "null_sink" input_stream: "z" })");
  EXPECT_NE(downstream.find("graph has a cycle through nodes: a, b"), std::string::npos)
      << downstream;
  EXPECT_EQ(downstream.find("graph has a cycle through nodes: a, b,"), std::string::npos)
      << downstream;
}

// A folder given as the graph file is said to be one (before: "graph has
// no nodes").
TEST(GraphValidation, AFolderAsTheGraphFileIsSaidToBeOne) {
  const testing::ScratchDir dir("graph_folder");
  try {
    parse_graph_file(dir.path().string());
    FAIL() << "a folder was parsed as a graph";
  } catch (const GraphError& e) {
    EXPECT_STREQ(e.what(), (dir.path().string() + ": is a folder, not a graph file").c_str());
  }
}

TEST(GraphValidation, ARequiredParameterWithoutAValueIsRefusedWithItsLine) {
  const auto e = error_of(R"(
node { name: "src" plugin: "file_source" output_stream: "x"
  param { key: "path" } }
node { name: "sink" plugin: "null_sink" input_stream: "x" })");
  EXPECT_NE(e.find("g.pbtxt:3:3: node 'src': required parameter 'path' of plugin file_source is "
                   "given without a value"),
            std::string::npos)
      << e;
}

TEST(GraphValidation, DuplicateNodeName) {
  const auto e = error_of(R"(
node { name: "a" plugin: "test_counter" output_stream: "x" }
node { name: "a" plugin: "null_sink" input_stream: "x" })");
  EXPECT_NE(e.find("g.pbtxt:3:1: duplicate node name 'a'"), std::string::npos) << e;
}

TEST(GraphValidation, PortNamesAreChecked) {
  const auto e = error_of(R"(
node { name: "src" plugin: "test_counter" output_stream: "signal:a" }
node { name: "sink" plugin: "null_sink" input_stream: "in:a" })");
  EXPECT_NE(e.find("node 'src': plugin test_counter has no output port 'signal'"),
            std::string::npos)
      << e;
}

TEST(GraphValidation, SetOverridesReplaceAndAreChecked) {
  auto parsed = parse_graph_text(kChain, "g.pbtxt");
  apply_override(parsed, "mid.gain=12");
  try {
    resolve_graph(parsed, testing::test_registry());
    FAIL();
  } catch (const GraphError& e) {
    EXPECT_NE(std::string(e.what()).find("--set mid.gain=12: node 'mid': parameter 'gain'"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(apply_override(parsed, "nobody.gain=1"), GraphError);
  EXPECT_THROW(apply_override(parsed, "malformed"), GraphError);
}

// A node name may have dots; a parameter name has none: --set splits at
// the last dot before '=' (a.b.gain=1.5 is node a.b, parameter gain).
TEST(GraphValidation, SetReachesANodeWhoseNameHasDots) {
  auto parsed = parse_graph_text(
      "node { name: \"src.left\" plugin: \"test_counter\" output_stream: \"a\" }\n"
      "node { name: \"sink\" plugin: \"null_sink\" input_stream: \"a\" }\n",
      "g.pbtxt");
  apply_override(parsed, "src.left.count=1.5");
  ASSERT_EQ(parsed.config.node(0).param_size(), 1);
  EXPECT_EQ(parsed.config.node(0).param(0).key(), "count");
  EXPECT_EQ(parsed.config.node(0).param(0).value(), "1.5");
}

// One graph file, many hosts: a binding's fields from the command line.
TEST(GraphValidation, SetOverridesNetworkBindingFields) {
  auto parsed = parse_graph_text(
      "node { name: \"src\" plugin: \"test_counter\" output_stream: \"a\" }\n"
      "network { stream: \"a\" endpoint: \"tcp://127.0.0.1:5555\" }\n",
      "g.pbtxt");
  apply_override(parsed, "network.a.endpoint=tcp://10.0.0.7:6000");
  apply_override(parsed, "network.a.mode=CONNECT");
  apply_override(parsed, "network.a.insecure=true");
  apply_override(parsed, "network.a.replay_seconds=2.5");
  apply_override(parsed, "network.a.trusted_key_file=k1.pub");
  apply_override(parsed, "network.a.trusted_key_file=k2.pub");
  const auto& b = parsed.config.network(0);
  EXPECT_EQ(b.endpoint(), "tcp://10.0.0.7:6000");
  EXPECT_EQ(b.mode(), graph::StreamBinding::CONNECT);
  EXPECT_TRUE(b.insecure());
  EXPECT_EQ(b.replay_seconds(), 2.5);
  ASSERT_EQ(b.trusted_key_file_size(), 2);  // repeated: each --set adds one
  EXPECT_EQ(b.trusted_key_file(1), "k2.pub");
  auto message = [&](const std::string& assignment) {
    try {
      apply_override(parsed, assignment);
    } catch (const GraphError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("network.b.endpoint=tcp://x:1"),
            "--set network.b.endpoint=tcp://x:1: no network binding of stream 'b' in the graph "
            "(bound: a)");
  EXPECT_EQ(message("network.a.endpiont=tcp://x:1"),
            "--set network.a.endpiont=tcp://x:1: a network binding has no field 'endpiont' (see "
            "docs/network.md)");
  EXPECT_EQ(message("network.a.mode=SIDEWAYS"),
            "--set network.a.mode=SIDEWAYS: 'SIDEWAYS' is not a valid mode (enum)");
  EXPECT_EQ(message("network.a.receivers=-1"),
            "--set network.a.receivers=-1: '-1' is not a valid receivers (uint32)");
}

}  // namespace
}  // namespace driftflow

namespace driftflow {
namespace {

TEST(GraphValidation, UnknownPluginWhoseLibraryWasRefusedSaysWhy) {
  const Registry registry({BAD_PLUGIN_DIR, TEST_PLUGIN_DIR});
  try {
    resolve_graph(
        parse_graph_text(R"(node { name: "n" plugin: "wrong_abi" output_stream: "a" })", "g.pbtxt"),
        registry);
    FAIL();
  } catch (const GraphError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown plugin 'wrong_abi'; its library was refused: "),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("plugin ABI version 999"), std::string::npos);
  }
}

}  // namespace
}  // namespace driftflow
