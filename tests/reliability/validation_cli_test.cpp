// What a run would refuse, validation refuses first (docs/reliability.md,
// class "validates, then fails"): parameter sets each valid on its own but
// not together are found by `validate` (and by `run` before any node
// starts), with the graph file's line and the node, exit code 2.
#include <gtest/gtest.h>

#include <ostream>
#include <string>
#include <vector>

#include "reliability_cli.hpp"

namespace driftflow::reliability {
namespace {

struct Case {
  const char* name;
  const char* plugin;
  const char* params;    // the node's param { } entries
  const char* expected;  // the refusal, after "g.pbtxt:3:1: node 'x': "
};

void PrintTo(const Case& c, std::ostream* out) { *out << c.name; }

const std::vector<Case> kCases = {
    {"allan_tau_zero", "allan_sink",
     R"(param { key: "tau" value: "list" } param { key: "taus" value: "1, 0" })",
     "parameter taus: every tau must be > 0, got 0"},
    {"allan_list_without_taus", "allan_sink", R"(param { key: "tau" value: "list" })",
     "parameter taus: tau=list needs a list of taus, e.g. 0.1,1,10"},
    {"allan_raw_channel_units", "allan_sink", R"(param { key: "channel_units" value: "LSB" })",
     "parameter channel_units: 'LSB' is raw counts, not a value in a physical unit; scale the "
     "channels first (their source's scale and unit)"},
    {"allan_no_fit_term", "allan_sink", R"(param { key: "fit_terms" value: "X" })",
     "parameter fit_terms: 'X' is not a term; use any of Q, N, B, K, R (e.g. N,B,K)"},
    {"identifier_window", "model_identifier", R"(param { key: "window" value: "20" })",
     "parameter window: 20 samples is fewer than ARMA(3,3) candidates need (80)"},
    {"centering_fixed", "centering", R"(param { key: "mode" value: "fixed" })",
     "mode 'fixed' needs parameter 'value' (one value, or one per channel)"},
    {"kalman_order", "ar_kalman",
     R"(param { key: "phi" value: "0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0.1" })",
     "phi has 17 coefficients; at most 16"},
};

class ValidationCli : public ::testing::TestWithParam<Case> {};

TEST_P(ValidationCli, ValidateRefusesWhatCreatingTheNodeWouldWithItsLine) {
  const Case& c = GetParam();
  if (!plugin_built(c.plugin)) GTEST_SKIP() << c.plugin << " not built in this tree";
  const testing::ScratchDir dir(std::string("rel_validation_") + c.name);
  const bool sink = std::string(c.plugin) == "allan_sink";
  const std::string graph =
      std::string("name: \"v\"\n") +
      "node { name: \"sim\" plugin: \"mems_sim_source\" output_stream: \"s\" param { key: "
      "\"samples\" value: \"2000\" } }\n" +
      "node { name: \"x\" plugin: \"" + c.plugin + "\" input_stream: \"in:s\"" +
      (sink ? "" : " output_stream: \"out:o\"") + " " + c.params + " }\n" +
      (sink ? "" : "node { name: \"sink\" plugin: \"null_sink\" input_stream: \"o\" }\n");
  expect_refused_at_validation(dir, graph, std::string("3:1: node 'x': ") + c.expected);
}

INSTANTIATE_TEST_SUITE_P(JointParameters, ValidationCli, ::testing::ValuesIn(kCases),
                         [](const auto& info) { return std::string(info.param.name); });

// Names become file names and endpoints: a node named "../../x" wrote its
// csv_sink file outside the output folder, NUL cut inproc endpoints short.
TEST(NameValidationCli, NodeStreamAndGraphNamesThatWouldNameFilesOrEndpointsBadlyAreRefused) {
  const testing::ScratchDir dir("rel_validation_names");
  struct Bad {
    std::string graph_name, node, stream, expected;
  };
  const std::vector<Bad> cases = {
      {"g", "../../evil", "a", "g.pbtxt:3:1: node name '../../evil' is not allowed"},
      {"g", "a/b", "a", "g.pbtxt:3:1: node name 'a/b' is not allowed"},
      {"g", "sink", "x/y", "g.pbtxt:2:43: node 'src': stream name 'x/y' is not allowed"},
      {"g", "sink", "x\\0y", "node 'src': stream name 'x\\x00y' is not allowed"},
      {"g", "two words", "a", "node name 'two words' is not allowed"},
      {"g", std::string(129, 'n'), "a", "node name '" + std::string(129, 'n') + "' is not allowed"},
      {"../up", "sink", "a", "g.pbtxt: graph name '../up' is not allowed"},
  };
  for (const auto& c : cases) {
    const std::string graph =
        "name: \"" + c.graph_name +
        "\"\nnode { name: \"src\" plugin: \"test_counter\" output_stream: \"" + c.stream +
        "\" }\nnode { name: \"" + c.node + "\" plugin: \"csv_sink\" input_stream: \"" + c.stream +
        "\" }\n";
    const auto r = run_graph_text(dir, graph);
    EXPECT_EQ(r.exit_code, 2) << graph << r.out;
    EXPECT_TRUE(has(r, c.expected)) << r.out;
    EXPECT_TRUE(has(r,
                    "a name is letters, digits, '_', '-' and '.' (not first), at most 128 "
                    "characters (it names files and network endpoints)"))
        << r.out;
    EXPECT_FALSE(has(r, "wrote ")) << "the sink ran: " << r.out;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "evil.csv"));
}

// Before the in-process data path, every link was an inproc socket: 600
// consumers of one output ran out of file descriptors after validation
// said ok. Now they run.
TEST(NameValidationCli, SixHundredConsumersOfOneOutputAndAChainOfSixHundredNodesRun) {
  const testing::ScratchDir dir("rel_validation_many");
  std::string fan =
      "name: \"fan\"\nnode { name: \"src\" plugin: \"test_counter\" output_stream: "
      "\"a\" param { key: \"samples\" value: \"10000\" } }\n";
  std::string chain =
      "name: \"chain\"\nnode { name: \"src\" plugin: \"test_counter\" "
      "output_stream: \"s0\" param { key: \"samples\" value: \"10000\" } }\n";
  for (int i = 0; i < 600; ++i) {
    const std::string n = std::to_string(i);
    fan +=
        "node { name: \"s" + n +
        "\" plugin: \"null_sink\" input_stream: \"a\" param { key: \"quiet\" value: \"true\" } }\n";
    chain += "node { name: \"n" + n + "\" plugin: \"test_fault\" input_stream: \"s" + n +
             "\" output_stream: \"s" + std::to_string(i + 1) + "\" }\n";
  }
  chain +=
      "node { name: \"end\" plugin: \"csv_sink\" input_stream: \"s600\" "
      "param { key: \"report_file\" value: \"end.csv\" } }\n";
  const auto fanned = run_graph_text(dir, fan, {}, "fan.pbtxt");
  EXPECT_EQ(fanned.exit_code, 0) << fanned.out.substr(0, 2000);
  const auto chained = run_graph_text(dir, chain, {}, "chain.pbtxt");
  EXPECT_EQ(chained.exit_code, 0) << chained.out.substr(0, 2000);
  EXPECT_EQ(testing::read_sink_csv(dir / "out" / "end.csv").size(), 10000u);
}

}  // namespace
}  // namespace driftflow::reliability
