// End to end through the driftflow executable: the allan_sink adapter in a
// graph (`driftflow run`), the `driftflow allan` verb, their errors, and the
// real T-stick record against numpy (skipped where ../shared/data is absent).
#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "allan_curve.hpp"
#include "test_noise.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using driftflow::testing::read_json;
using driftflow::testing::read_text;

class AllanCli : public ::testing::Test {
 protected:
  // TMPDIR is private to the test, so it can check that the verb cleans
  // up; stdout (the JSON) and stderr are kept apart.
  driftflow::testing::ProcessResult run(const std::vector<std::string>& args) {
    fs::create_directories(dir_ / "tmp");
    return driftflow::testing::run_cli(
        args, {.env = {"TMPDIR=" + (dir_ / "tmp").string()}, .merge_stderr = false});
  }

  fs::path write_column(const std::string& name, const std::vector<double>& y) {
    const auto p = dir_ / name;
    driftflow::testing::write_column(p, y);
    return p;
  }

  const driftflow::testing::ScratchDir dir_{"allan_cli"};
};

TEST_F(AllanCli, VerbPrintsTheSinksJsonForOneStream) {
  const double sigma = 2e-3, fs = 100.0;
  const auto y = allan_test::white(20000, sigma, 99, -9.80665);
  const auto csv = write_column("white.csv", y);
  const auto r =
      run({"allan", csv.string(), "--rate", "100", "--unit", "m/s^2", "--tau", "decade"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);  // stdout is only the JSON
  ASSERT_EQ(j["streams"].size(), 1u);
  const auto& s = j["streams"][0];
  EXPECT_EQ(s["label"], "white.csv");
  EXPECT_EQ(s["unit"], "m/s^2");
  EXPECT_EQ(s["n"], 20000);
  EXPECT_EQ(s["sample_rate_hz"], 100.0);
  // Same numbers as the core on the same samples: the verb runs the sink.
  allan::CurveOptions o;
  o.grid.kind = allan::GridKind::kDecade;
  const auto c = allan::compute_curve(y, fs, o);
  ASSERT_EQ(s["adev"].size(), c.points.size());
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    EXPECT_NEAR(s["adev"][i].get<double>() / c.points[i].adev, 1.0, 1e-12);
    EXPECT_DOUBLE_EQ(s["tau"][i].get<double>(), c.points[i].tau);
  }
  EXPECT_NEAR(s["velocity_random_walk"]["value"].get<double>() / (sigma / std::sqrt(fs)), 1.0,
              0.03);
  EXPECT_TRUE(fs::is_empty(dir_ / "tmp")) << "the verb left its result folder behind";
}

// The verbs' private result folders are made fresh (mkdtemp): a folder or
// a symbolic link already in TMPDIR under a name like theirs is neither
// written into nor removed. Before, the name was driftflow-allan-<pid>:
// a link there was followed, and a folder there was deleted at the end.
TEST_F(AllanCli, VerbsLeaveWhatTmpdirHeldAlone) {
  const auto csv = write_column("white.csv", allan_test::white(2000, 1e-3, 7, 0.0));
  const fs::path tmp = dir_ / "tmp", elsewhere = dir_ / "elsewhere";
  fs::create_directories(tmp / "driftflow-allan-XXXXXX");
  driftflow::testing::write_text(tmp / "driftflow-allan-XXXXXX" / "keep.txt", "mine\n");
  fs::create_directories(elsewhere);
  fs::create_directory_symlink(elsewhere, tmp / "driftflow-identify-XXXXXX");
  const auto allan = run({"allan", csv.string(), "--rate", "100"});
  EXPECT_EQ(allan.exit_code, 0) << allan.err;
  // "published 4 result files in TMP/driftflow-allan-ABCDEF (run STAMP-PID, ...": a
  // name of its own, not one anyone can tell from the process id.
  const std::string in = " result files in " + tmp.string() + "/driftflow-allan-";
  const auto at = allan.err.find(in), run_at = allan.err.find(" (run ", at);
  ASSERT_NE(run_at, std::string::npos) << allan.err;
  const std::string suffix = allan.err.substr(at + in.size(), run_at - at - in.size());
  const std::string run_id = allan.err.substr(run_at + 6, allan.err.find(',', run_at) - run_at - 6);
  EXPECT_EQ(suffix.size(), 6u) << suffix;
  EXPECT_NE(suffix, run_id.substr(run_id.rfind('-') + 1)) << "named after the process id";
  const auto identify = run({"identify", csv.string(), "--max-p", "1", "--max-q", "0"});
  EXPECT_EQ(identify.exit_code, 0) << identify.err;
  std::vector<std::string> held;
  for (const auto& entry : fs::directory_iterator(tmp)) held.push_back(entry.path().filename());
  std::sort(held.begin(), held.end());
  EXPECT_EQ(held, (std::vector<std::string>{"driftflow-allan-XXXXXX", "driftflow-identify-XXXXXX"}))
      << "the verbs left a result folder behind, or removed one of these";
  EXPECT_EQ(read_text(tmp / "driftflow-allan-XXXXXX" / "keep.txt"), "mine\n");
  EXPECT_TRUE(fs::is_empty(elsewhere)) << "nothing written through the link";
}

// `report` on the folder `allan --out` keeps: the verb's graph has no
// file, and a record without a unit of acceleration has no mg (before:
// "driftflow allan (, sha256 -...)" and "nan").
TEST_F(AllanCli, ReportOnTheVerbsFolderSaysWhatItHasNot) {
  const auto csv = write_column("white.csv", allan_test::white(2000, 1e-3, 7, 0.0));
  const auto kept =
      run({"allan", csv.string(), "--rate", "100", "--out", (dir_ / "kept").string()});
  ASSERT_EQ(kept.exit_code, 0) << kept.err;
  const auto report = run({"report", (dir_ / "kept").string()});
  ASSERT_EQ(report.exit_code, 0) << report.err;
  EXPECT_NE(report.out.find("graph file       driftflow allan (graph given by the program, not a file)"), std::string::npos)
      << report.out;
  EXPECT_NE(report.out.find("input            " + csv.string() + " ("), std::string::npos)
      << report.out;
  EXPECT_EQ(report.out.find("nan"), std::string::npos) << report.out;
  EXPECT_EQ(report.out.find("sha256 -"), std::string::npos) << report.out;
}

TEST_F(AllanCli, AnUnwritableTmpdirIsNamed) {
  const auto csv = write_column("white.csv", allan_test::white(2000, 1e-3, 7, 0.0));
  const auto r = driftflow::testing::run_cli(
      {"allan", csv.string(), "--rate", "100"},
      {.env = {"TMPDIR=" + (dir_ / "no-such-folder").string()}, .merge_stderr = false});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("driftflow allan: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("temporary"), std::string::npos) << r.err;
}

TEST_F(AllanCli, VerbRejectsABadTauGridAndAMissingRate) {
  const auto csv = write_column("x.csv", allan_test::white(100, 1.0, 1));
  auto r = run({"allan", csv.string(), "--rate", "100", "--tau", "weekly"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--tau: expected octave, decade or all, got 'weekly'"), std::string::npos)
      << r.err;
  r = run({"allan", csv.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("rate"), std::string::npos) << r.err;
  r = run({"allan", (dir_ / "missing.csv").string(), "--rate", "100"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("missing.csv"), std::string::npos) << r.err;
  // Errors name the option, not a line of the graph the verb builds.
  r = run({"allan", csv.string(), "--rate", "0"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("driftflow allan: --rate 0: expected a value in ["), std::string::npos)
      << r.err;
  r = run({"allan", csv.string(), "--rate", "100", "--unit", "m/s^2,m/s^2"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--unit m/s^2,m/s^2: 2 units for 1 channel(s)"), std::string::npos) << r.err;
  // Before: "driftflow allan:20:3: node 'allan': parameter 'ci' ...", or exit
  // 1 after the run for the names and the columns.
  for (const auto& [args, said] :
       {std::pair<std::vector<std::string>, std::string>{
            {"--ci", "bogus"}, "--ci bogus: expected one of chi2|simple, got 'bogus'"},
        {{"--names", "a,b"}, "--names a,b: 2 names for 1 channel(s); give one per column"},
        {{"--column", "1,,2"}, "--column 1,,2: parameter 'columns' (1,,2): an empty entry"},
        {{"--kalibr-inflation", "0"}, "--kalibr-inflation 0: expected a value in [1e-06, "}}) {
    std::vector<std::string> command{"allan", csv.string(), "--rate", "100"};
    command.insert(command.end(), args.begin(), args.end());
    r = run(command);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("driftflow allan: " + said), std::string::npos) << r.err;
  }
}

// Two interleaved channels of raw float32 (--format f32 --channels 2) give
// the curves of the same values written as two text columns; --column on a
// binary record is refused, since all of its channels are analysed.
TEST_F(AllanCli, VerbReadsABinaryRecordAsItsTextTwin) {
  const auto a = allan_test::white(4000, 2e-3, 5), b = allan_test::white(4000, 3e-3, 6);
  // Each float as the decimal text of its own (double) value: the two files
  // then hold the same numbers, not merely close ones.
  auto exact = [](float v) {
    char buf[32];
    return std::string(buf, std::to_chars(buf, buf + sizeof buf, static_cast<double>(v)).ptr);
  };
  std::vector<float> interleaved;
  std::string text;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const float fa = static_cast<float>(a[i]), fb = static_cast<float>(b[i]);
    interleaved.insert(interleaved.end(), {fa, fb});
    text += exact(fa) + "," + exact(fb) + "\n";
  }
  driftflow::testing::write_text(dir_ / "two.csv", text);
  std::ofstream(dir_ / "two.bin", std::ios::binary)
      .write(reinterpret_cast<const char*>(interleaved.data()),
             static_cast<std::streamsize>(interleaved.size() * sizeof(float)));
  const auto from_text =
      run({"allan", (dir_ / "two.csv").string(), "--rate", "100", "--column", "1,2"});
  const auto from_binary = run({"allan", (dir_ / "two.bin").string(), "--rate", "100", "--format",
                                "f32", "--channels", "2"});
  ASSERT_EQ(from_text.exit_code, 0) << from_text.err;
  ASSERT_EQ(from_binary.exit_code, 0) << from_binary.err;
  const auto t = nlohmann::json::parse(from_text.out), bin = nlohmann::json::parse(from_binary.out);
  ASSERT_EQ(bin["streams"].size(), 2u);
  for (std::size_t c = 0; c < 2; ++c) {
    EXPECT_EQ(bin["streams"][c]["n"], 4000);
    EXPECT_EQ(bin["streams"][c]["adev"], t["streams"][c]["adev"]) << "channel " << c;
  }
  const auto refused = run(
      {"allan", (dir_ / "two.bin").string(), "--rate", "100", "--format", "f32", "--column", "2"});
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("--column applies to text records"), std::string::npos) << refused.err;
}

TEST_F(AllanCli, GraphWithRawAndFilteredPortsWritesJsonCsvAndSvg) {
  const auto raw = write_column("raw.csv", allan_test::white(6000, 3e-3, 1));
  const auto filt = write_column("filt.csv", allan_test::white(6000, 3e-4, 2));
  const auto graph = dir_ / "g.pbtxt";
  std::ofstream(graph) << "name: \"t\"\n"
                       << "node { name: \"a\" plugin: \"file_source\" output_stream: \"ra\"\n"
                       << "  param { key: \"path\" value: \"" << raw.string() << "\" }\n"
                       << "  param { key: \"unit\" value: \"m/s^2\" } }\n"
                       << "node { name: \"b\" plugin: \"file_source\" output_stream: \"fi\"\n"
                       << "  param { key: \"path\" value: \"" << filt.string() << "\" }\n"
                       << "  param { key: \"unit\" value: \"m/s^2\" } }\n"
                       << "node { name: \"allan\" plugin: \"allan_sink\"\n"
                       << "  input_stream: \"filtered:fi\" input_stream: \"raw:ra\"\n"
                       << "  param { key: \"report_file\" value: \"study.json\" }\n"
                       << "  param { key: \"ci\" value: \"simple\" } }\n";
  const auto r = run({"run", graph.string(), "--out", (dir_ / "out").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = read_json(dir_ / "out" / "study.json");
  ASSERT_EQ(j["streams"].size(), 2u);
  EXPECT_EQ(j["streams"][0]["label"], "raw");  // port order, labels = port names
  EXPECT_EQ(j["streams"][1]["label"], "filtered");
  EXPECT_NE(j["streams"][0]["ci"]["method"].get<std::string>().find("1/sqrt(terms)"),
            std::string::npos);
  const double ratio = j["streams"][0]["bias_instability"]["adev"].get<double>() /
                       j["streams"][1]["bias_instability"]["adev"].get<double>();
  EXPECT_GT(ratio, 5.0);  // sigma ratio 10, minima of short white records scatter
  EXPECT_LT(ratio, 20.0);
  const std::string csv = read_text(dir_ / "out" / "study.csv");
  EXPECT_EQ(csv.rfind("label,unit,tau_s,", 0), 0u);
  EXPECT_EQ(read_text(dir_ / "out" / "study.svg").rfind("<?xml", 0), 0u);
  EXPECT_NE(r.err.find("raw: 6000 samples at 100 Hz"), std::string::npos) << r.err;
}

TEST_F(AllanCli, GraphErrorsNameTheParameter) {
  const auto raw = write_column("raw.csv", allan_test::white(100, 1.0, 1));
  const auto graph = dir_ / "g.pbtxt";
  std::ofstream(graph) << "name: \"t\"\n"
                       << "node { name: \"a\" plugin: \"file_source\" output_stream: \"ra\"\n"
                       << "  param { key: \"path\" value: \"" << raw.string() << "\" } }\n"
                       << "node { name: \"allan\" plugin: \"allan_sink\" input_stream: \"in:ra\"\n"
                       << "  param { key: \"tau\" value: \"list\" } }\n";
  const auto r = run({"run", graph.string(), "--out", (dir_ / "out").string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("taus"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("allan"), std::string::npos) << r.err;
}

TEST_F(AllanCli, RealTStickRecordMatchesNumpy) {
  const fs::path data = fs::path(DRIFTFLOW_SHARED_DATA_DIR) / "repoimu_tstick_static_100hz.csv";
  if (!fs::exists(data)) {
    GTEST_SKIP() << "real recordings not present at " << data
                 << " (../shared/data is not part of the repository)";
  }
  const auto r = run({"allan", data.string(), "--rate", "100", "--column", "8", "--skip-lines", "2",
                      "--delimiter", "semicolon", "--unit", "m/s^2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = nlohmann::json::parse(r.out)["streams"][0];
  const auto ref =
      read_json(std::string(DRIFTFLOW_FIXTURE_DIR) + "/allan_sink/tstick_reference.json");
  EXPECT_EQ(s["n"], ref["n"]);
  ASSERT_EQ(s["adev"].size(), ref["octave"].size());
  for (std::size_t i = 0; i < s["adev"].size(); ++i) {
    EXPECT_NEAR(s["adev"][i].get<double>() / ref["octave"][i]["adev"].get<double>(), 1.0, 1e-10);
    EXPECT_NEAR(s["adev_hi"][i].get<double>() / ref["octave"][i]["adev_hi"].get<double>(), 1.0,
                1e-10);
  }
}

}  // namespace
