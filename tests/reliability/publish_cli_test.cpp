// A run's results are published as a whole (docs/reliability.md, class
// "half-published results"): run.json lists every file with its size and
// SHA-256 (checked here against sha256sum, an independent implementation);
// a failed run leaves the folder as the previous run published it and sets
// its own files aside; `report` refuses a folder that mixes runs; a replay
// stopped early is published as partial, a live source stopped by Ctrl-C
// as complete.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "reliability_cli.hpp"

namespace driftflow::reliability {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

// test_counter -> a.csv, and through test_fault (a pass-through that fails
// where told) -> b.csv.
const std::string kTwoSinks = R"(name: "two"
node { name: "src" plugin: "test_counter" output_stream: "a"
       param { key: "samples" value: "1000" } param { key: "batch_size" value: "10" } }
node { name: "mid" plugin: "test_fault" input_stream: "a" output_stream: "b" }
node { name: "sink_a" plugin: "csv_sink" input_stream: "a" param { key: "report_file" value: "a.csv" } }
node { name: "sink_b" plugin: "csv_sink" input_stream: "b" param { key: "report_file" value: "b.csv" } }
)";

std::string sha256sum(const fs::path& file) {
  const auto r = testing::run_process({"/usr/bin/sha256sum", file.string()});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  return r.out.substr(0, 64);
}

// What a folder holds, file by file, hidden files and folders included.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file() && entry.path().filename() != ".publish.lock") {
      files[entry.path().lexically_relative(dir).string()] = testing::read_text(entry.path());
    }
  }
  return files;
}

// A staging folder or its lock file.
bool has_staging(const fs::path& dir) {
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().filename().string().rfind(".staging-", 0) == 0) return true;
  }
  return false;
}

testing::ProcessResult report(const fs::path& dir) { return testing::run_cli({"report", dir}); }

TEST(PublishCli, ARunListsEveryFileItPublishedWithItsSha256) {
  const testing::ScratchDir dir("rel_publish_list");
  const auto r = run_graph_text(dir, kTwoSinks);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto out = dir / "out";
  const auto manifest = testing::read_json(out / "run.json");
  EXPECT_EQ(manifest["status"], "complete");
  EXPECT_EQ(manifest["graph_name"], "two");
  EXPECT_EQ(manifest["exit_code"], 0);
  EXPECT_FALSE(manifest["run_id"].get<std::string>().empty());
  ASSERT_EQ(manifest["files"].size(), 2u) << manifest.dump(1);
  for (const auto& file : manifest["files"]) {
    const auto path = out / file["path"].get<std::string>();
    EXPECT_EQ(file["bytes"].get<std::uint64_t>(), fs::file_size(path)) << path;
    EXPECT_EQ(file["sha256"], sha256sum(path)) << path;
  }
  EXPECT_EQ(manifest["files"][0]["path"], "a.csv");
  EXPECT_EQ(manifest["files"][1]["path"], "b.csv");
  EXPECT_FALSE(has_staging(out)) << "the staging folder is left behind";
  // The log names each file as it is published, within the output folder
  // (before: by its path in the staging folder, gone once published).
  EXPECT_TRUE(has(r, "[sink_a] wrote 1000 rows to a.csv\n")) << r.out;
  EXPECT_TRUE(has(r, "[sink_b] wrote 1000 rows to b.csv\n")) << r.out;
  EXPECT_FALSE(has(r, ".staging-")) << r.out;
}

TEST(PublishCli, AFailedRunLeavesThePreviousResultsAsTheyWereAndSetsItsOwnAside) {
  const testing::ScratchDir dir("rel_publish_failed");
  const auto out = dir / "out";
  ASSERT_EQ(run_graph_text(dir, kTwoSinks).exit_code, 0);
  const auto before = snapshot(out);
  const auto r = run_graph_text(dir, kTwoSinks, {"--set", "mid.fail_in=finish"});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(has(r, "driftflow: the failed run's files are in " + (out / "failed-run").string() +
                         " (not published; " + out.string() + " keeps the results it had)"))
      << r.out;
  auto after = snapshot(out);
  std::erase_if(after, [](const auto& f) { return f.first.rfind("failed-run/", 0) == 0; });
  EXPECT_EQ(after, before) << "the published run changed";
  // sink_b had every sample but not the end of stream: its file is a partial.
  const auto aside = testing::read_json(out / "failed-run" / "run.json");
  EXPECT_EQ(aside["status"], "failed");
  EXPECT_EQ(aside["error"], "node 'mid': injected fault at end of stream");
  EXPECT_TRUE(fs::exists(out / "failed-run" / "b.csv.partial"));
  // report shows the published run, not the failed one.
  const auto shown = report(out);
  EXPECT_FALSE(has(shown, "FAILED")) << shown.out;
}

// A full disk at the end of a run (here a file size limit: the same EFBIG
// write error without privileges) publishes none of the run's files.
TEST(PublishCli, AWriteThatFailsAtTheEndPublishesNothing) {
  const testing::ScratchDir dir("rel_publish_fsize");
  const auto out = dir / "out";
  ASSERT_EQ(run_graph_text(dir, kTwoSinks).exit_code, 0);
  const auto before = snapshot(out);
  testing::write_text(dir / "big.pbtxt", kTwoSinks);
  const auto r = testing::run_process(
      {"/bin/sh", "-c",
       "ulimit -f 64; exec \"$0\" run \"$1\" --out \"$2\" --plugin-path \"$3\" --set "
       "src.samples=100000",
       DRIFTFLOW_CLI, (dir / "big.pbtxt").string(), out.string(), TEST_PLUGIN_DIR});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(has(r, "(disk full?)")) << r.out;
  auto after = snapshot(out);
  std::erase_if(after, [](const auto& f) { return f.first.rfind("failed-run/", 0) == 0; });
  EXPECT_EQ(after, before) << "part of the failed run was published";
}

// Publishing itself fails (here run.json cannot be replaced: a folder holds
// its name): the run's files stay unpublished, the previous ones in place.
TEST(PublishCli, APublishThatCannotReplaceTheManifestLeavesThePreviousRunInPlace) {
  const testing::ScratchDir dir("rel_publish_blocked");
  const auto out = dir / "out";
  ASSERT_EQ(run_graph_text(dir, kTwoSinks).exit_code, 0);
  const std::string a_before = testing::read_text(out / "a.csv");
  fs::remove(out / "run.json");
  fs::create_directories(out / "run.json");
  testing::write_text(out / "run.json" / "in-the-way", "x\n");
  const auto r = run_graph_text(dir, kTwoSinks, {"--set", "src.samples=10"});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(
      has(r, "driftflow: output folder " + out.string() + ": cannot publish the run's results: "))
      << r.out;
  EXPECT_EQ(testing::read_text(out / "a.csv"), a_before) << "a file of the run was published";
  // The next run into the folder finds the staging folder and sets it aside.
  fs::remove_all(out / "run.json");
  const auto next = run_graph_text(dir, kTwoSinks);
  ASSERT_EQ(next.exit_code, 0) << next.out;
  EXPECT_TRUE(has(next, "was left by a run that did not finish; its files are now in " +
                            (out / "failed-run").string()))
      << next.out;
  EXPECT_EQ(testing::read_sink_csv(out / "failed-run" / "a.csv").size(), 10u);
  EXPECT_EQ(testing::read_json(out / "failed-run" / "run.json")["status"], "failed");
}

TEST(PublishCli, ReportRefusesAFolderWhoseFilesAreNotThoseTheRunPublished) {
  const testing::ScratchDir dir("rel_publish_mix");
  const auto out = dir / "out";
  ASSERT_EQ(run_graph_text(dir, kTwoSinks).exit_code, 0);
  const std::string id = testing::read_json(out / "run.json")["run_id"];
  const std::string original = testing::read_text(out / "a.csv");

  testing::write_text(out / "a.csv", original + "1000,10,1000\n");
  auto r = report(out);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(has(r, (out / "a.csv").string() + ": " + std::to_string(original.size() + 13) +
                         " bytes, but run " + id + " published " + std::to_string(original.size()) +
                         ": the file changed after the run"))
      << r.out;
  EXPECT_TRUE(has(r, "no longer holds what run " + id + " published (the folder mixes runs)"))
      << r.out;

  std::string same_size = original;
  same_size[same_size.size() - 2] = same_size[same_size.size() - 2] == '9' ? '8' : '9';
  testing::write_text(out / "a.csv", same_size);
  r = report(out);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(has(r, (out / "a.csv").string() + ": its SHA-256 differs from what run " + id +
                         " published: the file changed after the run"))
      << r.out;

  fs::remove(out / "b.csv");
  r = report(out);
  EXPECT_TRUE(
      has(r, (out / "b.csv").string() + ": listed in run.json (run " + id + ") but missing"))
      << r.out;

  fs::remove(out / "run.json");
  r = report(out);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(has(r, "result files but no run.json, so nothing says they come from one run"))
      << r.out;
  // A folder of no run at all: a wrong argument, as verify says of it.
  const fs::path empty = out / "empty";
  fs::create_directories(empty);
  r = report(empty);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r, "no run.json: not the output folder of a driftflow run")) << r.out;
  EXPECT_EQ(testing::run_cli({"verify", empty}).exit_code, 2);
}

// Two runs of different graphs into one folder: the second replaces the
// first's files, removes those it did not write itself, and leaves alone
// what the user put there.
TEST(PublishCli, AFilePublishedByThePreviousRunAndNotRewrittenIsRemoved) {
  const testing::ScratchDir dir("rel_publish_replace");
  const auto out = dir / "out";
  ASSERT_EQ(run_graph_text(dir, kTwoSinks).exit_code, 0);
  testing::write_text(out / "notes.txt", "mine\n");
  const std::string one_sink = R"(name: "one"
node { name: "src" plugin: "test_counter" output_stream: "a" param { key: "samples" value: "10" } }
node { name: "sink_a" plugin: "csv_sink" input_stream: "a" param { key: "report_file" value: "a.csv" } }
)";
  const auto r = run_graph_text(dir, one_sink);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_FALSE(fs::exists(out / "b.csv")) << "a file of the previous run survived";
  EXPECT_EQ(testing::read_sink_csv(out / "a.csv").size(), 10u);
  EXPECT_EQ(testing::read_text(out / "notes.txt"), "mine\n");
  const auto manifest = testing::read_json(out / "run.json");
  ASSERT_EQ(manifest["files"].size(), 1u);
  EXPECT_EQ(manifest["graph_name"], "one");
}

TEST(PublishCli, AStagingFolderOfARunThatIsGoneIsSetAside) {
  const testing::ScratchDir dir("rel_publish_stale");
  const auto out = dir / "out";
  // What a killed run leaves: its staging folder, no process holding its lock.
  const auto stale = out / ".staging-20200101T000000Z-4242";
  fs::create_directories(stale);
  testing::write_text(stale / "r.csv.partial", "index,time_s,value\n0,0,0\n");
  const auto r = run_graph_text(dir, kTwoSinks);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(has(r, stale.string() +
                         " was left by a run that did not finish; its files are now in " +
                         (out / "failed-run").string()))
      << r.out;
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_EQ(testing::read_text(out / "failed-run" / "r.csv.partial"),
            "index,time_s,value\n0,0,0\n");
  const auto aside = testing::read_json(out / "failed-run" / "run.json");
  EXPECT_EQ(aside["status"], "failed");
  ASSERT_EQ(aside["files"].size(), 1u);
  EXPECT_EQ(aside["files"][0]["sha256"], sha256sum(out / "failed-run" / "r.csv.partial"));
}

// A run still going holds its staging folder's lock: a second run into the
// same folder leaves it alone.
TEST(PublishCli, TheStagingFolderOfARunStillGoingIsLeftAlone) {
  const testing::ScratchDir dir("rel_publish_live_staging");
  testing::write_text(dir / "slow.pbtxt", R"(name: "slow"
node { name: "src" plugin: "test_counter" output_stream: "a"
       param { key: "samples" value: "1000000000" } param { key: "sleep_ms" value: "2" } }
node { name: "sink" plugin: "csv_sink" input_stream: "a" param { key: "report_file" value: "slow.csv" } }
)");
  testing::Child slow =
      testing::spawn_cli({"run", (dir / "slow.pbtxt").string(), "--out", (dir / "out").string(),
                          "--plugin-path", TEST_PLUGIN_DIR},
                         dir / "slow.log");
  ASSERT_TRUE(testing::wait_until([&] {
    return fs::exists(testing::staged_path(dir / "out", "slow.csv.tmp"));
  })) << testing::read_text(slow.log);
  const auto r = run_graph_text(dir, kTwoSinks);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_FALSE(has(r, "was left by a run that did not finish")) << r.out;
  ::kill(slow.pid, SIGINT);
  EXPECT_EQ(testing::wait_exit(slow), 130) << testing::read_text(slow.log);
  EXPECT_GT(testing::read_sink_csv(dir / "out" / "slow.csv").size(), 0u);
  EXPECT_FALSE(fs::exists(dir / "out" / "failed-run"));
}

TEST(PublishCli, NamesOutsideTheFolderOrReservedForPublishingAreRefusedAtValidation) {
  const testing::ScratchDir dir("rel_publish_names");
  for (const std::string name : {"../x.csv", "sub/../../x.csv", "run.json", "failed-run/x.csv"}) {
    const auto r = run_graph_text(dir, R"(name: "n"
node { name: "src" plugin: "test_counter" output_stream: "a" }
node { name: "sink" plugin: "csv_sink" input_stream: "a" param { key: "report_file" value: ")" +
                                           name + R"(" } }
)");
    EXPECT_EQ(r.exit_code, 2) << name << ": " << r.out;
    EXPECT_TRUE(has(r, "g.pbtxt:3:1: node 'sink': parameter 'report_file' (" + name + ") "))
        << r.out;
    EXPECT_TRUE(has(r, name.find("..") != std::string::npos
                           ? "leads out of the output folder"
                           : "is a name driftflow keeps for the run's manifest"))
        << r.out;
    EXPECT_FALSE(has(r, "wrote ")) << "the sink ran: " << r.out;
  }
}

testing::Child start(const fs::path& dir, const std::string& graph) {
  testing::write_text(dir / "g.pbtxt", graph);
  return testing::spawn_cli({"run", (dir / "g.pbtxt").string(), "--out", (dir / "out").string(),
                             "--plugin-path", TEST_PLUGIN_DIR},
                            dir / "log.txt");
}

// Ends the child with `signal` once it has run for `after`; its log.
std::string stop_after(testing::Child& child, int signal, std::chrono::milliseconds after,
                       int expected_exit) {
  std::this_thread::sleep_for(after);
  EXPECT_TRUE(testing::running(child)) << testing::read_text(child.log);
  ::kill(child.pid, signal);
  const testing::ExitStatus status = testing::wait_status(child, 60s);
  const std::string log = testing::read_text(child.log);
  EXPECT_FALSE(status.timed_out) << log;
  EXPECT_EQ(status.exit_code, expected_exit) << log;
  return log;
}

TEST(PublishCli, AReplayStoppedBeforeTheEndIsPublishedAsPartial) {
  if (!plugin_built("centering")) GTEST_SKIP() << "centering not built in this tree";
  const testing::ScratchDir dir("rel_publish_partial");
  constexpr std::size_t kSamples = 20'000'000;
  write_constant_f32(dir / "x.f32", kSamples);
  // csv_sink, on the source's thread, writes text: seconds for 2e7 rows,
  // long enough to interrupt the replay.
  testing::Child child = start(dir, R"(name: "replay"
node { name: "source" plugin: "file_source" output_stream: "raw"
  param { key: "path" value: ")" + (dir / "x.f32").string() +
                                        R"(" } param { key: "format" value: "f32" } }
node { name: "sink" plugin: "csv_sink" input_stream: "raw" param { key: "report_file" value: "r.csv" } }
node { name: "center" plugin: "centering" input_stream: "raw" output_stream: "centered"
  param { key: "mode" value: "fixed" } param { key: "value" value: "1.5" } }
node { name: "drop" plugin: "null_sink" input_stream: "centered" param { key: "quiet" value: "true" } }
)");
  const std::string log = stop_after(child, SIGTERM, 500ms, 143);
  EXPECT_NE(log.find("driftflow: results published as partial (run.json says why): "
                     "node 'source': " +
                     (dir / "x.f32").string() + ": replay stopped after "),
            std::string::npos)
      << log;
  const auto out = dir / "out";
  const auto manifest = testing::read_json(out / "run.json");
  EXPECT_EQ(manifest["status"], "partial");
  EXPECT_EQ(manifest["exit_code"], 143);
  ASSERT_EQ(manifest["partial"].size(), 1u) << manifest.dump(1);
  const std::string why = manifest["partial"][0];
  EXPECT_NE(why.find(" of 20000000 samples"), std::string::npos) << why;
  // The count in run.json is the number of rows the sink wrote.
  const auto rows = testing::read_sink_csv(out / "r.csv").size();
  EXPECT_NE(why.find("replay stopped after " + std::to_string(rows) + " of "), std::string::npos)
      << why << " vs " << rows << " rows";
  // A result read alone says so too.
  const auto centering = testing::read_json(out / "centering.json");
  EXPECT_EQ(centering["run"]["status"], "partial");
  EXPECT_EQ(centering["run"]["run_id"], manifest["run_id"]);
  EXPECT_EQ(centering["run"]["partial"][0], why);
  const auto shown = report(out);
  EXPECT_EQ(shown.exit_code, 0) << shown.out;
  EXPECT_TRUE(has(shown, "PARTIAL: " + why)) << shown.out;
}

TEST(PublishCli, ALiveSourceEndedByCtrlCIsACompleteRunAndARecordOfAGivenLengthIsNot) {
  const testing::ScratchDir dir("rel_publish_live");
  const std::string live = R"(name: "live"
node { name: "sim" plugin: "mems_sim_source" output_stream: "raw"
  param { key: "sample_rate_hz" value: "100" } param { key: "realtime" value: "true" }
  param { key: "batch_size" value: "10" } }
node { name: "sink" plugin: "csv_sink" input_stream: "raw" param { key: "report_file" value: "r.csv" } }
)";
  testing::Child child = start(dir, live);
  stop_after(child, SIGINT, 1s, 130);
  EXPECT_EQ(testing::read_json(dir / "out" / "run.json")["status"], "complete");

  // The same simulator asked for 60 s of record, stopped after one.
  std::string bounded_graph = live;
  bounded_graph.insert(bounded_graph.find("param { key: \"batch_size\""),
                       "param { key: \"duration_s\" value: \"60\" } ");
  testing::Child bounded = start(dir, bounded_graph);
  const std::string log = stop_after(bounded, SIGINT, 1s, 130);
  const auto manifest = testing::read_json(dir / "out" / "run.json");
  EXPECT_EQ(manifest["status"], "partial") << log;
  ASSERT_EQ(manifest["partial"].size(), 1u);
  const auto rows = testing::read_sink_csv(dir / "out" / "r.csv").size();
  EXPECT_EQ(manifest["partial"][0],
            "node 'sim': simulation stopped after " + std::to_string(rows) + " of 6000 samples");
}

}  // namespace
}  // namespace driftflow::reliability
