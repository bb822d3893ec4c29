// Units are checked before anything runs (docs/reliability.md, class U):
// a stream in LSB into an Allan sink that reports in mg, a record in g
// where the graph states m/s^2, a model identified on a stream in another
// unit, two summands in different units, a conversion asked for on a
// stream without a unit. Each is refused by `validate` and by `run` with
// the graph file's line, the node and both units, exit code 2; within a
// class the values convert by the defined factors.
#include <gtest/gtest.h>

#include <fstream>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "driftflow/text.hpp"
#include "reliability_cli.hpp"

namespace driftflow::reliability {
namespace {

struct Case {
  const char* name;
  std::vector<const char*> plugins;  // skipped when one is not built
  std::string graph;                 // RECORD stands for a small CSV record
  std::string expected;              // after "DIR/g.pbtxt:"
};

void PrintTo(const Case& c, std::ostream* out) { *out << c.name; }

std::string source(const char* name, const char* unit) {
  return std::string("node { name: \"") + name + "\" plugin: \"file_source\" output_stream: \"" +
         name + "\" param { key: \"path\" value: \"RECORD\" } param { key: \"sample_rate_hz\" " +
         "value: \"100\" }" +
         (unit ? std::string(" param { key: \"unit\" value: \"") + unit + "\" }" : "") + " }\n";
}

const std::vector<Case> kCases = {
    {"lsb_into_allan",
     {"serial_source", "allan_sink"},
     "name: \"u\"\n"
     "node { name: \"source\" plugin: \"serial_source\" output_stream: \"raw\" param { key: "
     "\"device\" value: \"/dev/null\" } param { key: \"unit\" value: \"LSB\" } }\n"
     "node { name: \"allan\" plugin: \"allan_sink\" input_stream: \"raw:raw\" }\n",
     "3:1: node 'allan': input 'raw' expects values in a physical unit, not raw counts (LSB, "
     "counts) but stream 'raw' from source.out carries 'LSB'; set source.scale and source.unit"},
    {"g_where_the_graph_states_m_s2",
     {},
     "name: \"u\"\n" + source("raw", "g") +
         "network { stream: \"raw\" endpoint: \"tcp://127.0.0.1:5\" insecure: true unit: "
         "\"m/s^2\" }\n",
     "3:1: network binding of stream 'raw' declares unit 'm/s^2' but stream 'raw' from raw.out "
     "carries 'g'; convert it upstream, or correct network.raw.unit or raw.unit if one of them "
     "is mislabelled"},
    {"model_from_a_stream_in_another_unit",
     {"model_identifier", "ar_kalman"},
     "name: \"u\"\n" + source("a", "m/s^2") + source("b", "g") +
         "node { name: \"ident\" plugin: \"model_identifier\" input_stream: \"a\" output_stream: "
         "\"model:model\" }\n"
         "node { name: \"kalman\" plugin: \"ar_kalman\" input_stream: \"in:b\" input_stream: "
         "\"model:model\" output_stream: \"out:f\" }\n"
         "node { name: \"sink\" plugin: \"null_sink\" input_stream: \"f\" }\n",
     "5:1: node 'kalman': input 'model' must carry the unit of input 'in' (stream 'b' carries "
     "'g') but stream 'model' from ident.model carries 'm/s^2'; bring both to one unit upstream, "
     "or correct a.unit if it is mislabelled"},
    {"combine_of_two_units",
     {"combine"},
     "name: \"u\"\n" + source("a", "m/s^2") + source("b", "g") +
         "node { name: \"sum\" plugin: \"combine\" input_stream: \"a:a\" input_stream: \"b:b\" "
         "output_stream: \"c\" }\n"
         "node { name: \"sink\" plugin: \"null_sink\" input_stream: \"c\" }\n",
     "4:1: node 'sum': input 'b' must carry the unit of input 'a' (stream 'a' carries 'm/s^2') "
     "but stream 'b' from b.out carries 'g'; bring both to one unit upstream, or correct b.unit "
     "if it is mislabelled"},
    {"conversion_of_a_stream_without_unit",
     {},
     "name: \"u\"\n" + source("raw", nullptr) +
         "node { name: \"sink\" plugin: \"csv_sink\" input_stream: \"raw\" param { key: \"unit\" "
         "value: \"mg\" } }\n",
     "3:1: node 'sink': input 'in' is converted to 'mg' (sink.unit) but stream 'raw' from raw.out "
     "carries no unit; set raw.unit"},
    {"conversion_across_classes",
     {},
     "name: \"u\"\n" + source("raw", "deg/s") +
         "node { name: \"sink\" plugin: \"csv_sink\" input_stream: \"raw\" param { key: \"unit\" "
         "value: \"mg\" } }\n",
     "3:1: node 'sink': input 'in' is converted to 'mg' (sink.unit) but stream 'raw' from raw.out "
     "carries 'deg/s', not an acceleration (m/s^2, g, mg, ug); set raw.unit"},
    {"model_of_one_channel_for_a_stream_of_two_units",
     {"model_identifier", "ar_kalman"},
     "name: \"u\"\n"
     "node { name: \"imu\" plugin: \"mems_sim_source\" output_stream: \"imu\" param { key: "
     "\"samples\" value: \"100\" } param { key: \"channels\" value: \"1\" } param { key: "
     "\"gyro_channels\" value: \"1\" } }\n"
     "node { name: \"ident\" plugin: \"model_identifier\" input_stream: \"imu\" output_stream: "
     "\"model:model\" }\n"
     "node { name: \"kalman\" plugin: \"ar_kalman\" input_stream: \"in:imu\" input_stream: "
     "\"model:model\" output_stream: \"out:f\" }\n"
     "node { name: \"sink\" plugin: \"null_sink\" input_stream: \"f\" }\n",
     "4:1: node 'kalman': input 'model' must carry the unit of input 'in' (stream 'imu' carries "
     "'m/s^2,rad/s') but stream 'model' from ident.model carries 'm/s^2'; bring both to one unit "
     "upstream, or correct imu.unit or imu.gyro_unit if it is mislabelled"},
    {"gyro_channels_into_an_acceleration_conversion",
     {},
     "name: \"u\"\n"
     "node { name: \"imu\" plugin: \"mems_sim_source\" output_stream: \"imu\" param { key: "
     "\"samples\" value: \"100\" } param { key: \"channels\" value: \"3\" } param { key: "
     "\"gyro_channels\" value: \"3\" } }\n"
     "node { name: \"sink\" plugin: \"csv_sink\" input_stream: \"imu\" param { key: \"unit\" "
     "value: \"mg\" } }\n",
     "3:1: node 'sink': input 'in' is converted to 'mg' (sink.unit) but stream 'imu' from imu.out "
     "carries 'rad/s', not an acceleration (m/s^2, g, mg, ug); set imu.unit or imu.gyro_unit"},
};

std::string with_record(std::string graph, const std::filesystem::path& record) {
  for (auto at = graph.find("RECORD"); at != std::string::npos; at = graph.find("RECORD")) {
    graph.replace(at, 6, record.string());
  }
  return graph;
}

class UnitValidationCli : public ::testing::TestWithParam<Case> {};

TEST_P(UnitValidationCli, IsRefusedBeforeAnythingRunsWithTheLineTheNodeAndBothUnits) {
  const Case& c = GetParam();
  for (const char* plugin : c.plugins) {
    if (!plugin_built(plugin)) GTEST_SKIP() << plugin << " not built in this tree";
  }
  const testing::ScratchDir dir(std::string("rel_units_") + c.name);
  testing::write_text(dir / "r.csv", "1\n2\n3\n");
  expect_refused_at_validation(dir, with_record(c.graph, dir / "r.csv"), c.expected);
}

INSTANTIATE_TEST_SUITE_P(Mismatches, UnitValidationCli, ::testing::ValuesIn(kCases),
                         [](const auto& info) { return std::string(info.param.name); });

// What the checks must let through: two spellings of one unit, a record
// without a unit or in a unit outside the table into allan_sink (its
// terms are then in the stream's own unit), a stream's own time column
// consumed by resample.
TEST(UnitValidationCli, GraphsWhoseUnitsAgreeValidate) {
  for (const char* plugin : {"combine", "allan_sink", "resample"}) {
    if (!plugin_built(plugin)) GTEST_SKIP() << plugin << " not built in this tree";
  }
  const testing::ScratchDir dir("rel_units_accepted");
  testing::write_text(dir / "r.csv", "0,1\n0.01,2\n0.02,3\n");
  const std::vector<std::string> graphs = {
      "name: \"u\"\n" + source("a", "m/s^2") + source("b", "m / s2") +
          "node { name: \"sum\" plugin: \"combine\" input_stream: \"a:a\" input_stream: \"b:b\" "
          "output_stream: \"c\" }\nnode { name: \"sink\" plugin: \"null_sink\" input_stream: "
          "\"c\" }\n",
      "name: \"u\"\n" + source("raw", nullptr) +
          "node { name: \"allan\" plugin: \"allan_sink\" input_stream: \"in:raw\" }\n",
      "name: \"u\"\n" + source("raw", "1") +
          "node { name: \"allan\" plugin: \"allan_sink\" input_stream: \"in:raw\" }\n",
      "name: \"u\"\n" + source("raw", "V") +
          "node { name: \"allan\" plugin: \"allan_sink\" input_stream: \"in:raw\" }\n",
      "name: \"u\"\nnode { name: \"raw\" plugin: \"file_source\" output_stream: \"raw\" param { "
      "key: \"path\" value: \"RECORD\" } param { key: \"columns\" value: \"1,2\" } param { "
      "key: \"unit\" value: \"s,m/s^2\" } }\n"
      "node { name: \"grid\" plugin: \"resample\" input_stream: \"raw\" output_stream: \"g\" "
      "param { key: \"sample_rate_hz\" value: \"100\" } }\n"
      "node { name: \"allan\" plugin: \"allan_sink\" input_stream: \"in:g\" param { key: "
      "\"reference_bias_mg\" value: \"1\" } }\n",
  };
  for (const auto& graph : graphs) {
    testing::write_text(dir / "g.pbtxt", with_record(graph, dir / "r.csv"));
    const auto validated = cli_with_test_plugins({"validate", (dir / "g.pbtxt").string()});
    EXPECT_EQ(validated.exit_code, 0) << graph << validated.out;
  }
}

// A unit outside the table is let through (a voltage, a time column's
// seconds); one that differs from a unit of the table only by its case or
// a missing square is said, with the unit it most likely meant: `G` for
// `g` would otherwise give an Allan report without its mg columns.
TEST(UnitValidationCli, AUnitOutsideTheTableValidatesWithAWarningThatNamesIt) {
  if (!plugin_built("allan_sink")) GTEST_SKIP() << "allan_sink not built in this tree";
  const testing::ScratchDir dir("rel_units_unknown");
  testing::write_text(dir / "r.csv", "1\n2\n3\n");
  const std::string file = (dir / "g.pbtxt").string();
  // `driftflow validate` on a source `raw` of unit `unit` feeding `node`.
  const auto validate = [&](const char* unit, const std::string& node) {
    testing::write_text(dir / "g.pbtxt",
                        with_record("name: \"u\"\n" + source("raw", unit) + node, dir / "r.csv"));
    return cli_with_test_plugins({"validate", file});
  };
  const std::string allan =
      "node { name: \"allan\" plugin: \"allan_sink\" input_stream: \"in:raw\"";
  struct Expected {
    const char* unit;
    std::string warning;  // "" for none
  };
  const std::string said = " is not one driftflow knows (docs/units.md), so nothing converts it; ";
  const std::vector<Expected> cases = {
      {"G", file + ":2:1: raw.unit: unit 'G'" + said + "did you mean 'g'?"},
      {"m/s", file + ":2:1: raw.unit: unit 'm/s'" + said + "did you mean 'm/s^2'?"},
      {"V", ""},
      {"mg", ""},
  };
  for (const auto& c : cases) {
    const auto validated = validate(c.unit, allan + " }\n");
    EXPECT_EQ(validated.exit_code, 0) << c.unit << ": " << validated.out;
    if (c.warning.empty()) {
      EXPECT_FALSE(has(validated, "warning")) << c.unit << ": " << validated.out;
    } else {
      EXPECT_TRUE(has(validated, "driftflow: warning: " + c.warning))
          << c.unit << ": " << validated.out;
    }
  }
  // Every unit a node is given, not only a source's: allan_sink's
  // channel_units, channel by channel.
  const auto channel =
      validate(nullptr, allan + " param { key: \"channel_units\" value: \"G\" } }\n");
  EXPECT_EQ(channel.exit_code, 0) << channel.out;
  EXPECT_TRUE(has(channel, "driftflow: warning: " + file + ":3:1: allan.channel_units: unit 'G'" +
                               said + "did you mean 'g'?"))
      << channel.out;
  // Where the unit is refused, the warning says why it may have been.
  const auto refused = validate("G",
                                "node { name: \"sink\" plugin: \"csv_sink\" input_stream: "
                                "\"raw\" param { key: \"unit\" value: \"mg\" } }\n");
  EXPECT_EQ(refused.exit_code, 2) << refused.out;
  EXPECT_TRUE(has(refused, "carries 'G', not an acceleration")) << refused.out;
  EXPECT_TRUE(has(refused, "driftflow: warning: " + file + ":2:1: raw.unit: unit 'G'" + said +
                               "did you mean 'g'?"))
      << refused.out;
  // The allan verb says it of its option, not of the graph it builds.
  const auto verb =
      cli_with_test_plugins({"allan", (dir / "r.csv").string(), "--rate", "100", "--unit", "G"});
  EXPECT_TRUE(has(verb,
                  "driftflow allan: warning: --unit G: 'G' is not a unit driftflow knows "
                  "(docs/units.md), so nothing converts it; did you mean 'g'?"))
      << verb.out;
  EXPECT_FALSE(has(verb, "driftflow allan:2:1")) << verb.out;
  // A network binding's declared unit is said the same way, at its line.
  testing::write_text(dir / "g.pbtxt",
                      "name: \"u\"\nnode { name: \"sink\" plugin: \"null_sink\" "
                      "input_stream: \"raw\" }\nnetwork { stream: \"raw\" endpoint: "
                      "\"tcp://127.0.0.1:5\" insecure: true unit: \"MG\" }\n");
  const auto received = cli_with_test_plugins({"validate", file});
  EXPECT_EQ(received.exit_code, 0) << received.out;
  EXPECT_TRUE(has(received, "driftflow: warning: " + file + ":3:1: network.raw.unit: unit 'MG'" +
                                said + "did you mean 'mg'?"))
      << received.out;
}

std::vector<double> values_of(const std::filesystem::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  std::vector<double> out;
  while (std::getline(in, line)) out.push_back(std::stod(line.substr(line.rfind(',') + 1)));
  return out;
}

// csv_sink's `unit` converts by the definitions: 1 g = 9.80665 m/s^2
// exactly, 1 mg = 1e-3 g; the values are the record's times the factor.
TEST(UnitConversionCli, EachChannelConvertsFromItsOwnUnit) {
  const testing::ScratchDir dir("rel_units_channels");
  testing::write_text(dir / "r.csv", "1,1,1.025\n");
  const std::string graph = with_record(
      "name: \"u\"\nnode { name: \"raw\" plugin: \"file_source\" output_stream: \"raw\" param { "
      "key: \"path\" value: \"RECORD\" } param { key: \"columns\" value: \"1,2,3\" } param { "
      "key: \"unit\" value: \"m/s^2,g,mg\" } param { key: \"sample_rate_hz\" value: \"1\" } }\n"
      "node { name: \"sink\" plugin: \"csv_sink\" input_stream: \"raw\" param { key: \"unit\" "
      "value: \"ug\" } param { key: \"index_and_time\" value: \"false\" } param { key: "
      "\"report_file\" value: \"v.csv\" } }\n",
      dir / "r.csv");
  const auto ran = run_graph_text(dir, graph);
  ASSERT_EQ(ran.exit_code, 0) << ran.out;
  // 1 m/s^2 = 1e6 / 9.80665 ug (one division, correctly rounded); 1 g =
  // 1e6 ug and 1.025 mg = 1025 ug exactly (one whole-number factor).
  EXPECT_EQ(testing::read_text(dir / "out" / "v.csv"),
            "value_1,value_2,value_3\n" + shortest_text(1e6 / 9.80665) + ",1e+06,1025\n");
}

TEST(UnitConversionCli, CsvSinkWritesInTheUnitItIsAskedFor) {
  const testing::ScratchDir dir("rel_units_conversion");
  testing::write_text(dir / "r.csv", "1\n-0.5\n2.25\n0\n");
  struct Conversion {
    const char *from, *to;
    std::vector<double> expected;
  };
  const std::vector<Conversion> conversions = {
      {"g", "m/s^2", {9.80665, -4.903325, 2.25 * 9.80665, 0.0}},
      {"g", "mg", {1000.0, -500.0, 2250.0, 0.0}},
      {"mg", "g", {0.001, -0.0005, 0.00225, 0.0}},
      {"m/s^2", "m/s^2", {1.0, -0.5, 2.25, 0.0}},
  };
  for (const auto& c : conversions) {
    const std::string graph = with_record(
        "name: \"u\"\n" + source("raw", c.from) +
            "node { name: \"sink\" plugin: \"csv_sink\" input_stream: \"raw\" param { key: "
            "\"unit\" value: \"" +
            c.to + "\" } param { key: \"report_file\" value: \"v.csv\" } }\n",
        dir / "r.csv");
    const auto ran = run_graph_text(dir, graph);
    ASSERT_EQ(ran.exit_code, 0) << ran.out;
    EXPECT_TRUE(has(ran, std::string("values written in ") + c.to)) << ran.out;
    const auto values = values_of(dir / "out" / "v.csv");
    ASSERT_EQ(values.size(), c.expected.size()) << c.from << " -> " << c.to;
    for (std::size_t i = 0; i < values.size(); ++i) {
      EXPECT_DOUBLE_EQ(values[i], c.expected[i]) << c.from << " -> " << c.to << " row " << i;
    }
  }
}

}  // namespace
}  // namespace driftflow::reliability
