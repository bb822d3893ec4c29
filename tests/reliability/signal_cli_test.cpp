// Stop signals (docs/reliability.md, class "signals"): a paced replay stops
// within a fraction of a second of Ctrl-C even when one batch spans
// minutes; SIGHUP (a dropped ssh session) drains like SIGTERM; a second
// Ctrl-C exits at once with its own code; a verb whose reader goes away
// (SIGPIPE) still removes its temporary folder.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "reliability_cli.hpp"

namespace driftflow::reliability {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

// file_source replaying `samples` samples at `rate_hz` in real time into
// csv_sink's r.csv (default batch_size 1024: at 10 Hz one batch is 102 s).
std::string paced_replay(const fs::path& dir, int samples, const std::string& rate_hz) {
  std::string text;
  for (int i = 0; i < samples; ++i) text += std::to_string(i) + "\n";
  testing::write_text(dir / "x.csv", text);
  return R"(name: "paced"
node { name: "source" plugin: "file_source" output_stream: "raw"
  param { key: "path" value: ")" +
         (dir / "x.csv").string() + R"(" } param { key: "sample_rate_hz" value: ")" + rate_hz +
         R"(" }
  param { key: "realtime" value: "true" } }
node { name: "sink" plugin: "csv_sink" input_stream: "raw" param { key: "report_file" value: "r.csv" } }
)";
}

testing::Child start(const fs::path& dir, const std::string& graph) {
  testing::write_text(dir / "g.pbtxt", graph);
  return testing::spawn_cli({"run", (dir / "g.pbtxt").string(), "--out", (dir / "out").string(),
                             "--plugin-path", TEST_PLUGIN_DIR},
                            dir / "log.txt");
}

TEST(SignalCli, CtrlCStopsAPacedReplayAtOnceEvenWhenABatchSpansMinutes) {
  const testing::ScratchDir dir("rel_signal_paced");
  testing::Child child = start(dir, paced_replay(dir, 3000, "10"));
  std::this_thread::sleep_for(1s);
  ASSERT_TRUE(testing::running(child)) << testing::read_text(dir / "log.txt");
  const auto sent = std::chrono::steady_clock::now();
  ::kill(child.pid, SIGINT);
  // Before, the source slept out its batch: 102 s at 10 Hz.
  const testing::ExitStatus status = testing::wait_status(child, 5s);
  const auto took = std::chrono::steady_clock::now() - sent;
  ASSERT_FALSE(status.timed_out) << "still sleeping 5 s after Ctrl-C";
  const std::string log = testing::read_text(dir / "log.txt");
  EXPECT_EQ(status.exit_code, 130) << log;
  // The samples whose time had come are the result, and the log says so.
  const auto rows = testing::read_sink_csv(dir / "out" / "r.csv");
  EXPECT_GE(rows.size(), 5u);
  EXPECT_LE(rows.size(), 30u);
  EXPECT_NE(log.find("replay stopped after " + std::to_string(rows.size()) +
                     " samples (stop requested before the end of the file)"),
            std::string::npos)
      << log;
  RecordProperty(
      "stop_ms",
      std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(took).count()));
}

// A replay at full speed stopped by SIGTERM says how much of the file it
// read, so its results are not taken for those of the whole record.
TEST(SignalCli, AReplayStoppedBeforeTheEndSaysHowMuchItRead) {
  const testing::ScratchDir dir("rel_signal_replay");
  constexpr std::size_t kSamples = 20'000'000;
  write_constant_f32(dir / "x.f32", kSamples);
  // csv_sink writes text: seconds for 2e7 rows, long enough to interrupt.
  testing::Child child = start(dir, R"(name: "replay"
node { name: "source" plugin: "file_source" output_stream: "raw"
  param { key: "path" value: ")" + (dir / "x.f32").string() +
                                        R"(" } param { key: "format" value: "f32" } }
node { name: "sink" plugin: "csv_sink" input_stream: "raw" param { key: "report_file" value: "r.csv" } }
)");
  std::this_thread::sleep_for(500ms);
  ASSERT_TRUE(testing::running(child)) << testing::read_text(dir / "log.txt");
  ::kill(child.pid, SIGTERM);
  const testing::ExitStatus status = testing::wait_status(child, 30s);
  const std::string log = testing::read_text(dir / "log.txt");
  ASSERT_FALSE(status.timed_out) << log;
  EXPECT_EQ(status.exit_code, 143) << log;
  EXPECT_NE(log.find(" of 20000000 samples (stop requested before the end of the file)"),
            std::string::npos)
      << log;
}

TEST(SignalCli, SighupDrainsLikeSigtermAndWritesTheResult) {
  const testing::ScratchDir dir("rel_signal_hup");
  testing::Child child = start(dir, paced_replay(dir, 3000, "1000"));
  std::this_thread::sleep_for(1s);
  ASSERT_TRUE(testing::running(child)) << testing::read_text(dir / "log.txt");
  ::kill(child.pid, SIGHUP);
  const testing::ExitStatus status = testing::wait_status(child, 10s);
  const std::string log = testing::read_text(dir / "log.txt");
  ASSERT_FALSE(status.timed_out) << log;
  EXPECT_EQ(status.signal, 0) << "killed by the signal instead of draining";
  EXPECT_EQ(status.exit_code, 129) << log;
  EXPECT_TRUE(log.find("stopped by signal 1") != std::string::npos) << log;
  EXPECT_TRUE(fs::exists(dir / "out" / "r.csv")) << log;
  EXPECT_FALSE(fs::exists(dir / "out" / "r.csv.tmp"));
}

TEST(SignalCli, ASecondCtrlCExitsAtOnceWithItsOwnCode) {
  if (!plugin_built("model_identifier")) GTEST_SKIP() << "model_identifier not built in this tree";
  const testing::ScratchDir dir("rel_signal_twice");
  // The identifier fits the whole ARMA(3,3) grid at the end of the stream:
  // seconds of draining after the first Ctrl-C.
  const std::string graph = R"(name: "fits"
node { name: "source" plugin: "file_source" output_stream: "raw"
  param { key: "path" value: ")" +
                            std::string(DRIFTFLOW_SOURCE_DIR) +
                            R"(/data/static_sim_100hz.csv" } }
node { name: "identify" plugin: "model_identifier" input_stream: "in:raw" output_stream: "out:passed" }
node { name: "sink" plugin: "null_sink" input_stream: "passed" param { key: "quiet" value: "true" } }
)";
  testing::Child child = start(dir, graph);
  // The first Ctrl-C must find the identifier draining, so it waits for
  // the source to have sent the whole file (its closing log line): a fixed
  // delay was sometimes shorter than an ASan build's start-up, and the
  // first signal then ended a graph that had read nothing.
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (testing::read_text(dir / "log.txt").find("static_sim_100hz.csv: 12000 samples") ==
             std::string::npos &&
         testing::running(child) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(5ms);
  }
  ASSERT_TRUE(testing::running(child)) << testing::read_text(dir / "log.txt");
  ::kill(child.pid, SIGINT);
  std::this_thread::sleep_for(100ms);
  ::kill(child.pid, SIGINT);
  const testing::ExitStatus status = testing::wait_status(child, 5s);
  const std::string log = testing::read_text(dir / "log.txt");
  ASSERT_FALSE(status.timed_out) << log;
  EXPECT_EQ(status.exit_code, 3) << log;
  EXPECT_TRUE(log.find("stopped at once by a second signal; nothing drained") != std::string::npos)
      << log;
  EXPECT_FALSE(fs::exists(dir / "out" / "identify.json"));
}

// The identify verb analyses a file the user no longer wants analysed once
// Ctrl-C is pressed: its fits (seconds for the ARMA(3,3) grid) are given up
// at once. In a graph the identifier finishes instead (on_stop: finish):
// there Ctrl-C ends a live capture, whose record is then identified.
TEST(SignalCli, CtrlCStopsTheIdentifyVerbsFitsAtOnce) {
  if (!plugin_built("model_identifier")) GTEST_SKIP() << "model_identifier not built in this tree";
  const testing::ScratchDir dir("rel_signal_identify");
  fs::create_directories(dir / "tmp");
  testing::Child child = testing::spawn_cli(
      {"identify", std::string(DRIFTFLOW_SOURCE_DIR) + "/data/static_sim_100hz.csv"},
      dir / "log.txt");
  std::this_thread::sleep_for(500ms);
  ASSERT_TRUE(testing::running(child)) << testing::read_text(dir / "log.txt");
  ::kill(child.pid, SIGINT);
  const testing::ExitStatus status = testing::wait_status(child, 5s);
  const std::string log = testing::read_text(dir / "log.txt");
  ASSERT_FALSE(status.timed_out) << "still fitting 5 s after Ctrl-C";
  EXPECT_EQ(status.exit_code, 130) << log;
  EXPECT_NE(log.find("stop requested during the ARMA fits of the window of samples 0..11999: no "
                     "model identified"),
            std::string::npos)
      << log;
}

TEST(SignalCli, AVerbWhoseReaderGoesAwayStillRemovesItsTemporaryFolder) {
  if (!plugin_built("model_identifier")) GTEST_SKIP() << "model_identifier not built in this tree";
  const testing::ScratchDir dir("rel_signal_pipe");
  fs::create_directories(dir / "tmp");
  // `true` exits without reading: identify's JSON goes into a closed pipe.
  const auto r =
      testing::run_process({"/bin/sh", "-c",
                            std::string(DRIFTFLOW_CLI) + " identify " + DRIFTFLOW_SOURCE_DIR +
                                "/data/static_sim_100hz.csv --max-q 0 | true"},
                           {.env = {"TMPDIR=" + (dir / "tmp").string()}});
  EXPECT_EQ(r.exit_code, 0) << r.out;  // the shell's status: that of `true`
  EXPECT_TRUE(fs::is_empty(dir / "tmp")) << "identify left its result folder behind";
}

}  // namespace
}  // namespace driftflow::reliability
