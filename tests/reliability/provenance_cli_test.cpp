// Every run says where its results came from: run.json holds this
// driftflow's version and revision, the graph file with its SHA-256 and
// resolved text, every node's plugin and library, every input the sources
// read with its SHA-256, the network streams; every JSON result carries the
// run id and the graph's SHA-256. The hashes are checked against sha256sum
// (an independent implementation). Each graph in graphs/ is run, with its
// inputs replaced where it needs a device, a key or a large record;
// `driftflow verify` notices an input or a result that changed.
#include <fstream>
#include <functional>
#include <random>
#include <utility>

#include "reliability_cli.hpp"

namespace driftflow::reliability {
namespace {

namespace fs = std::filesystem;

const fs::path kSource = DRIFTFLOW_SOURCE_DIR;

std::string sha256sum(const fs::path& file) {
  const auto r = testing::run_process({"/usr/bin/sha256sum", file.string()});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  return r.out.substr(0, 64);
}

std::string absolute(const fs::path& path) {
  return fs::absolute(kSource / path).lexically_normal().string();
}

// The provenance of the run published in `out` of `graph_file`, whose
// sources read `inputs` (absolute paths).
// Returns how many JSON results it checked.
std::size_t expect_provenance(const fs::path& out, const fs::path& graph_file,
                              const std::vector<std::string>& inputs) {
  const auto run = testing::read_json(out / "run.json");
  const std::string graph_sha = sha256sum(graph_file);
  EXPECT_FALSE(run["driftflow"]["version"].get<std::string>().empty());
  EXPECT_FALSE(run["driftflow"]["source_revision"].get<std::string>().empty());
  EXPECT_FALSE(run["driftflow"]["compiler"].get<std::string>().empty());
  EXPECT_FALSE(run["host"].get<std::string>().empty());
  EXPECT_EQ(run["graph"]["path"], fs::absolute(graph_file).lexically_normal().string());
  EXPECT_EQ(run["graph"]["sha256"], graph_sha);
  EXPECT_EQ(run["graph"]["bytes"], fs::file_size(graph_file));
  EXPECT_NE(run["graph"]["resolved_text"].get<std::string>().find("node {"), std::string::npos);
  EXPECT_FALSE(run["nodes"].empty());
  for (const auto& node : run["nodes"]) {
    EXPECT_TRUE(fs::exists(node["library"].get<std::string>())) << node.dump();
    EXPECT_FALSE(node["version"].get<std::string>().empty()) << node.dump();
  }
  for (const auto& expected : inputs) {
    bool listed = false;
    for (const auto& input : run["inputs"]) {
      if (input["path"] != expected) continue;
      listed = true;
      if (input.contains("kind")) continue;  // a device: nothing to hash
      EXPECT_EQ(input["sha256"], sha256sum(expected)) << expected;
      EXPECT_EQ(input["bytes"], fs::file_size(expected)) << expected;
    }
    EXPECT_TRUE(listed) << expected << " is not among the inputs: " << run["inputs"].dump(1);
  }
  // Every JSON result says which run and which graph it comes from.
  std::size_t json_results = 0;
  for (const auto& file : run["files"]) {
    const fs::path path = out / file["path"].get<std::string>();
    if (path.extension() != ".json") continue;
    ++json_results;
    const auto result = testing::read_json(path);
    EXPECT_EQ(result["run"]["run_id"], run["run_id"]) << path;
    EXPECT_EQ(result["run"]["graph_sha256"], graph_sha) << path;
  }
  return json_results;
}

struct GraphCase {
  const char* graph;
  std::vector<const char*> plugins;  // the test skips when one is not built
  std::vector<std::string> sets;     // with DIR for the scratch folder
  std::vector<std::string> inputs;   // relative to the source folder, or DIR/...
  bool writes_json = true;           // some node writes a JSON result
};

void PrintTo(const GraphCase& c, std::ostream* out) { *out << c.graph; }

std::string with_dir(std::string text, const fs::path& dir) {
  for (auto at = text.find("DIR"); at != std::string::npos; at = text.find("DIR")) {
    text.replace(at, 3, dir.string());
  }
  return text;
}

class ProvenanceCli : public ::testing::TestWithParam<GraphCase> {};

TEST_P(ProvenanceCli, EveryResultOfTheGraphSaysWhereItCameFrom) {
  const GraphCase& c = GetParam();
  for (const char* plugin : c.plugins) {
    if (!plugin_built(plugin)) GTEST_SKIP() << plugin << " not built in this tree";
  }
  const testing::ScratchDir dir(std::string("rel_provenance_") + c.graph);
  // A small raw record for bench_chain, a text stream for the serial graphs
  // (serial_source reads a regular file as it reads a port).
  write_constant_f32(dir / "in.f32", 10000);
  std::mt19937 random(2024);
  std::normal_distribution<double> noise(0.0, 0.003);
  std::string lines;
  for (int i = 0; i < 3000; ++i) {
    lines += std::to_string(noise(random)) + "," + std::to_string(noise(random)) + "," +
             std::to_string(-9.8 + noise(random)) + "\n";
  }
  testing::write_text(dir / "serial.txt", lines);
  std::vector<std::string> inputs;
  for (const auto& input : c.inputs) {
    inputs.push_back(input.find("DIR") == 0 ? with_dir(input, dir) : absolute(input));
  }
  for (const auto& input : inputs) {
    if (!fs::exists(input)) GTEST_SKIP() << "input absent here: " << input;
  }
  std::vector<std::string> args{
      "run",           (kSource / "graphs" / (std::string(c.graph) + ".pbtxt")).string(),
      "--out",         (dir / "out").string(),
      "--plugin-path", DRIFTFLOW_PLUGIN_DIR};
  for (const auto& set : c.sets) args.insert(args.end(), {"--set", with_dir(set, dir)});
  const auto r = testing::run_cli(args, {.cwd = kSource});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto json_results = expect_provenance(
      dir / "out", kSource / "graphs" / (std::string(c.graph) + ".pbtxt"), inputs);
  if (c.writes_json) {
    EXPECT_GT(json_results, 0u);
  }
}

const std::string kStatic = "data/static_sim_100hz.csv";

INSTANTIATE_TEST_SUITE_P(
    Graphs, ProvenanceCli,
    ::testing::Values(
        GraphCase{"passthrough", {"file_source", "csv_sink"}, {}, {kStatic}, false},
        GraphCase{"make_static_sim", {"mems_sim_source", "csv_sink"}, {}, {}, false},
        GraphCase{"static_drift",
                  {"file_source", "centering", "model_identifier", "ar_kalman", "allan_sink"},
                  {},
                  {kStatic}},
        GraphCase{"static_drift_sim",
                  {"mems_sim_source", "centering", "model_identifier", "ar_kalman", "allan_sink"},
                  {},
                  {}},
        GraphCase{"pendulum",
                  {"file_source", "resample", "pendulum_subtractor", "ar_kalman", "pendulum_plot",
                   "combine"},
                  {},
                  {"../shared/data/repoimu_pendulum_damped_test03_trial1_segment1.csv"}},
        GraphCase{
            "pendulum_sim",
            {"mems_sim_source", "pendulum_subtractor", "ar_kalman", "pendulum_plot", "combine"},
            {},
            {}},
        GraphCase{"imu_noise", {"mems_sim_source", "allan_sink"}, {"sim.duration_s=600"}, {}},
        GraphCase{"bench_chain",
                  {"file_source", "centering", "ar_kalman", "null_sink"},
                  {"source.path=DIR/in.f32"},
                  {"DIR/in.f32"}},
        GraphCase{"serial_capture",
                  {"serial_source", "csv_sink"},
                  {"source.device=DIR/serial.txt"},
                  {"DIR/serial.txt"}},  // serial_stats.json
        GraphCase{"serial_static",
                  {"serial_source", "centering", "model_identifier", "ar_kalman", "allan_sink"},
                  {"source.device=DIR/serial.txt"},
                  {"DIR/serial.txt"}}),
    [](const auto& info) { return std::string(info.param.graph); });

// graphs/net_capture.pbtxt and graphs/net_process.pbtxt as two processes,
// with keys made by `driftflow keygen`: each run.json names its stream's
// endpoint and peer id, and the receiver's says how many samples it got.
TEST(ProvenanceNetwork, TheCaptureAndProcessingGraphsNameTheirStreams) {
  if (!plugin_built("mems_sim_source") || !plugin_built("centering") || !plugin_built("csv_sink")) {
    GTEST_SKIP() << "the network graphs' plugins are not all built in this tree";
  }
  const testing::ScratchDir dir("rel_provenance_network");
  fs::create_directories(dir / "keys");
  for (const char* name : {"capture", "process"}) {
    ASSERT_EQ(testing::run_cli({"keygen", (dir / "keys" / name).string()}).exit_code, 0);
  }
  // The capture binds an ephemeral port and logs it; the processing graph
  // connects to what it logged.
  ::setenv("DRIFTFLOW_KEYS", (dir / "keys").c_str(), 1);
  ::setenv("DRIFTFLOW_BIND", "tcp://127.0.0.1:*", 1);
  testing::Child capture =
      testing::spawn_cli({"run", (kSource / "graphs/net_capture.pbtxt").string(), "--out",
                          (dir / "capture").string(), "--plugin-path", DRIFTFLOW_PLUGIN_DIR},
                         dir / "capture.log");
  const std::string line = testing::wait_for(dir / "capture.log", "bound at ", &capture);
  ASSERT_FALSE(line.empty()) << testing::read_text(dir / "capture.log");
  const std::string endpoint = line.substr(std::string("bound at ").size());
  ::setenv("DRIFTFLOW_CAPTURE", endpoint.c_str(), 1);
  const auto processed =
      testing::run_cli({"run", (kSource / "graphs/net_process.pbtxt").string(), "--out",
                        (dir / "process").string(), "--plugin-path", DRIFTFLOW_PLUGIN_DIR, "--set",
                        "network.raw.state_file=" + (dir / "position").string()});
  const int captured = testing::wait_exit(capture);
  ::unsetenv("DRIFTFLOW_KEYS");
  ::unsetenv("DRIFTFLOW_BIND");
  ::unsetenv("DRIFTFLOW_CAPTURE");
  ASSERT_EQ(processed.exit_code, 0) << processed.out;
  ASSERT_EQ(captured, 0) << testing::read_text(dir / "capture.log");
  expect_provenance(dir / "capture", kSource / "graphs/net_capture.pbtxt", {});
  expect_provenance(dir / "process", kSource / "graphs/net_process.pbtxt", {});
  const auto sent = testing::read_json(dir / "capture" / "run.json")["network"];
  const auto received = testing::read_json(dir / "process" / "run.json")["network"];
  ASSERT_EQ(sent.size(), 1u);
  ASSERT_EQ(received.size(), 1u);
  EXPECT_EQ(sent[0]["direction"], "sent");
  // The port the capture bound, with what the binding said beside it.
  EXPECT_EQ(sent[0]["endpoint"], endpoint);
  EXPECT_EQ(sent[0]["endpoint_configured"], "tcp://127.0.0.1:*");
  EXPECT_EQ(sent[0]["bind"], true);
  EXPECT_EQ(received[0]["direction"], "received");
  EXPECT_EQ(received[0]["endpoint"], endpoint);
  EXPECT_FALSE(received[0].contains("endpoint_configured")) << "connected where it was told";
  EXPECT_FALSE(received[0]["peer_id"].get<std::string>().empty());
  EXPECT_EQ(received[0]["samples"], 12000) << received.dump(1);
  EXPECT_EQ(received[0]["gaps"], 0);
}

TEST(ProvenanceVerify, VerifyNoticesAnInputOrAResultThatChanged) {
  if (!plugin_built("file_source") || !plugin_built("csv_sink")) GTEST_SKIP();
  const testing::ScratchDir dir("rel_provenance_verify");
  std::string record;
  for (int i = 0; i < 100; ++i) record += std::to_string(i) + "\n";
  testing::write_text(dir / "x.csv", record);
  const auto r = run_graph_text(dir, file_to_csv(dir / "x.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto out = dir / "out";
  auto v = testing::run_cli({"verify", out.string()});
  EXPECT_EQ(v.exit_code, 0) << v.out;
  EXPECT_TRUE(has(v, "ok       input  " + (dir / "x.csv").string())) << v.out;
  EXPECT_TRUE(has(v, "ok       input  " + (dir / "g.pbtxt").string())) << v.out;
  EXPECT_TRUE(has(v, "ok       results: the 1 files the run published")) << v.out;

  testing::write_text(dir / "x.csv", record + "100\n");
  v = testing::run_cli({"verify", out.string()});
  EXPECT_EQ(v.exit_code, 1) << v.out;
  EXPECT_TRUE(has(v, "CHANGED  input  " + (dir / "x.csv").string() + ": " +
                         std::to_string(record.size() + 4) + " bytes now, " +
                         std::to_string(record.size()) + " when the run read it"))
      << v.out;

  std::string same_size = record;
  same_size[0] = '9';
  testing::write_text(dir / "x.csv", same_size);
  v = testing::run_cli({"verify", out.string()});
  EXPECT_EQ(v.exit_code, 1) << v.out;
  EXPECT_TRUE(has(v, "CHANGED  input  " + (dir / "x.csv").string() +
                         ": its SHA-256 differs from when the run read it"))
      << v.out;

  fs::remove(dir / "x.csv");
  testing::write_text(out / "r.csv", "index,time_s,value\n");
  v = testing::run_cli({"verify", out.string()});
  EXPECT_EQ(v.exit_code, 1) << v.out;
  EXPECT_TRUE(has(v, "CHANGED  input  " + (dir / "x.csv").string() + ": missing")) << v.out;
  EXPECT_TRUE(has(v, "CHANGED  result " + (out / "r.csv").string() + ": ")) << v.out;
  EXPECT_TRUE(has(v, "driftflow verify: 2 files no longer as run ")) << v.out;
}

// A run.json whose provenance was edited into other types: report and
// verify name the field (before: the JSON library's own text, such as
// "[json.exception.type_error.306] cannot use value() with string").
TEST(ProvenanceVerify, AProvenanceFieldOfTheWrongTypeIsNamed) {
  if (!plugin_built("file_source") || !plugin_built("csv_sink")) GTEST_SKIP();
  const testing::ScratchDir dir("rel_provenance_types");
  testing::write_text(dir / "x.csv", "1\n2\n3\n");
  const auto r = run_graph_text(dir, file_to_csv(dir / "x.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto out = dir / "out";
  const auto published = testing::read_json(out / "run.json");
  const std::pair<std::string, std::function<void(nlohmann::json&)>> edits[] = {
      {"inputs", [](nlohmann::json& j) { j["inputs"] = "x"; }},
      {"inputs[0].path", [](nlohmann::json& j) { j["inputs"][0]["path"] = 7; }},
      {"graph", [](nlohmann::json& j) { j["graph"] = 3; }},
      {"graph.bytes", [](nlohmann::json& j) { j["graph"]["bytes"] = "many"; }},
      {"driftflow.version", [](nlohmann::json& j) { j["driftflow"]["version"] = 1; }},
  };
  for (const auto& [field, edit] : edits) {
    nlohmann::json edited = published;
    edit(edited);
    testing::write_text(out / "run.json", edited.dump(1));
    for (const char* verb : {"report", "verify"}) {
      const auto v = testing::run_cli({verb, out.string()});
      EXPECT_EQ(v.exit_code, 1) << verb << " " << field << ": " << v.out;
      EXPECT_TRUE(
          has(v, (out / "run.json").string() + ": field '" + field + "' has the wrong type"))
          << verb << " " << field << ": " << v.out;
      EXPECT_FALSE(has(v, "json.exception")) << v.out;
    }
  }
}

}  // namespace
}  // namespace driftflow::reliability
