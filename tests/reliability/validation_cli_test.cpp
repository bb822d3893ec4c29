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
  testing::write_text(dir / "g.pbtxt", graph);
  const std::string expected = (dir / "g.pbtxt").string() + ":3:1: node 'x': " + c.expected;
  const auto validated = cli_with_test_plugins({"validate", (dir / "g.pbtxt").string()});
  EXPECT_EQ(validated.exit_code, 2) << validated.out;
  EXPECT_TRUE(has(validated, expected)) << validated.out;
  const auto ran = run_graph_text(dir, graph);
  EXPECT_EQ(ran.exit_code, 2) << ran.out;
  EXPECT_TRUE(has(ran, expected)) << ran.out;
}

INSTANTIATE_TEST_SUITE_P(JointParameters, ValidationCli, ::testing::ValuesIn(kCases),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace driftflow::reliability
