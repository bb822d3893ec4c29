// A graph killed with SIGKILL at random moments and resumed from its last
// committed checkpoint each time ends with exactly the results of a run
// that was never interrupted: filtered.csv byte for byte, and every JSON
// result (allan.json's curves, kalman.json, centering.json,
// identify.json) equal value for value (docs/checkpoint.md).
#include <signal.h>
#include <stdlib.h>

#include <algorithm>
#include <chrono>
#include <random>
#include <thread>

#include "checkpoint_cli.hpp"
#include "kill_resume.hpp"

namespace driftflow::checkpoint_test {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

TEST(KillResume, StreamingChainKilledThreeTimesEqualsAnUninterruptedRun) {
  if (!plugins_built(kStreamingPlugins))
    GTEST_SKIP() << "the streaming chain's plugins are not built";
  testing::ScratchDir scratch("kill_stream");
  write_record(scratch.path() / "record.csv", 1'000'000);
  testing::write_text(scratch.path() / "g.pbtxt", streaming_graph(scratch.path() / "record.csv"));
  // Paced (4 s at 250 kHz), so that the kills land in the middle of the
  // stream; the timestamps come from the sample index, paced or not.
  kill_resume_and_compare(scratch.path(),
                          {(scratch.path() / "g.pbtxt").string(), "--set", "source.realtime=true",
                           "--set", "source.sample_rate_hz=250000"},
                          {3, "100ms", 400ms});
  // The stream was cut at each kill: the csv goes on from the committed row.
  const auto rows = testing::read_sink_samples(scratch.path() / "killed" / "filtered.csv");
  ASSERT_EQ(rows.size(), 1'000'000u);
  for (std::size_t i = 0; i < rows.size(); ++i) ASSERT_EQ(rows[i].index, i);
}

// graphs/static_drift.pbtxt with a running mean and the identifier on
// windows of 50,000 samples: a model reaches ar_kalman's model input every
// window while samples flow, so checkpoints hold the identifier's window,
// ar_kalman's model and filters, the held batches and allan's record.
TEST(KillResume, StaticDriftGraphKilledTwiceEqualsAnUninterruptedRun) {
  if (!plugins_built({"file_source", "centering", "model_identifier", "ar_kalman", "allan_sink",
                      "csv_sink"})) {
    GTEST_SKIP() << "the static-drift graph's plugins are not built";
  }
  testing::ScratchDir scratch("kill_static");
  write_record(scratch.path() / "record.csv", 200'000);
  kill_resume_and_compare(scratch.path(),
                          {std::string(DRIFTFLOW_SOURCE_DIR) + "/graphs/static_drift.pbtxt",
                           "--set", "source.path=" + (scratch.path() / "record.csv").string(),
                           "--set", "source.realtime=true", "--set", "source.sample_rate_hz=100000",
                           "--set", "center.mode=running", "--set", "identify.window=50000"},
                          {2, "100ms", 300ms});
}

// Two sources on threads of their own meet at allan_sink: markers of one
// checkpoint align across independent threads (a paced record and a
// paced simulator, in batches of other sizes).
TEST(KillResume, AJoinOfTwoSourcesKilledTwiceEqualsAnUninterruptedRun) {
  if (!plugins_built({"file_source", "mems_sim_source", "allan_sink", "csv_sink"})) {
    GTEST_SKIP() << "the join graph's plugins are not built";
  }
  testing::ScratchDir scratch("kill_join");
  write_record(scratch.path() / "record.csv", 200'000);
  testing::write_text(scratch.path() / "g.pbtxt", R"(name: "join"
node { name: "record" plugin: "file_source" output_stream: "a"
  param { key: "path" value: ")" + (scratch.path() / "record.csv").string() +
                                                      R"(" }
  param { key: "sample_rate_hz" value: "100000" } param { key: "unit" value: "m/s^2" }
  param { key: "batch_size" value: "1000" } param { key: "realtime" value: "true" } }
node { name: "sim" plugin: "mems_sim_source" output_stream: "b"
  param { key: "sample_rate_hz" value: "100000" } param { key: "samples" value: "150000" }
  param { key: "white_density" value: "0.002" } param { key: "ar_phi" value: "0.9" }
  param { key: "ar_sigma" value: "0.001" } param { key: "seed" value: "7" }
  param { key: "batch_size" value: "250" } param { key: "realtime" value: "true" } }
node { name: "allan" plugin: "allan_sink" input_stream: "raw:a" input_stream: "filtered:b"
  param { key: "tau" value: "octave" } }
node { name: "csv" plugin: "csv_sink" input_stream: "a" param { key: "report_file" value: "a.csv" } }
)");
  kill_resume_and_compare(scratch.path(), {(scratch.path() / "g.pbtxt").string()},
                          {2, "100ms", 300ms});
}

// SIGTERM (a host shutting down) before the end of a replay: nothing is
// published as partial; the run is kept, and --resume finishes it.
TEST(KillResume, SigtermBeforeTheEndKeepsTheRunForResume) {
  if (!plugins_built(kStreamingPlugins))
    GTEST_SKIP() << "the streaming chain's plugins are not built";
  testing::ScratchDir scratch("sigterm");
  const fs::path dir = scratch.path();
  write_record(dir / "record.csv", 400'000);
  testing::write_text(dir / "g.pbtxt", streaming_graph(dir / "record.csv"));
  const std::vector<std::string> graph{"run",   (dir / "g.pbtxt").string(),
                                       "--set", "source.realtime=true",
                                       "--set", "source.sample_rate_hz=100000"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> all = graph;
    all.insert(all.end(), extra.begin(), extra.end());
    return all;
  };
  ASSERT_EQ(testing::run_cli(with({"--out", (dir / "plain").string()})).exit_code, 0);
  const std::vector<std::string> checkpointed{"--out",
                                              (dir / "out").string(),
                                              "--checkpoint",
                                              (dir / "state").string(),
                                              "--checkpoint-every",
                                              "100ms"};
  testing::Child child = testing::spawn_cli(with(checkpointed), dir / "term.log");
  ASSERT_TRUE(testing::wait_until([&] { return committed_id(dir / "state") > 0; }, 60s));
  std::this_thread::sleep_for(300ms);
  ASSERT_TRUE(testing::running(child));
  ::kill(child.pid, SIGTERM);
  EXPECT_EQ(testing::wait_exit(child), 143);
  EXPECT_NE(testing::read_text(dir / "term.log")
                .find("before the end of its input; nothing published: continue it with --resume"),
            std::string::npos)
      << testing::read_text(dir / "term.log");
  EXPECT_FALSE(fs::exists(dir / "out" / "run.json"));
  auto resume = checkpointed;
  resume.push_back("--resume");
  const auto resumed = testing::run_cli(with(resume));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out;
  EXPECT_EQ(published_results(dir / "out"), published_results(dir / "plain"));
}

// Killed after publishing but before the checkpoint said so: --resume
// finds the run's results in OUT, runs nothing and marks DIR finished.
TEST(KillResume, ARunKilledAfterPublishingIsNotRunAgain) {
  if (!plugins_built(kStreamingPlugins))
    GTEST_SKIP() << "the streaming chain's plugins are not built";
  testing::ScratchDir scratch("published");
  const fs::path dir = scratch.path();
  write_record(dir / "record.csv", 100'000);
  testing::write_text(dir / "g.pbtxt", streaming_graph(dir / "record.csv"));
  const std::vector<std::string> args{"run",
                                      (dir / "g.pbtxt").string(),
                                      "--set",
                                      "source.realtime=true",
                                      "--set",
                                      "source.sample_rate_hz=100000",
                                      "--out",
                                      (dir / "out").string(),
                                      "--checkpoint",
                                      (dir / "state").string(),
                                      "--checkpoint-every",
                                      "100ms"};
  testing::Child child = testing::spawn_cli(args, dir / "run.log");
  ASSERT_TRUE(testing::wait_until([&] { return committed_id(dir / "state") > 0; }, 60s));
  const std::string unfinished = testing::read_text(dir / "state" / "checkpoint");
  ASSERT_EQ(testing::wait_exit(child), 0) << testing::read_text(dir / "run.log");
  const std::string published = testing::read_text(dir / "out" / "run.json");
  // The state of a kill between the last rename into OUT and DIR's update.
  testing::write_text(dir / "state" / "checkpoint", unfinished);
  auto resume = args;
  resume.push_back("--resume");
  const auto r = testing::run_cli(resume);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("had published its results"), std::string::npos) << r.out;
  EXPECT_EQ(testing::read_text(dir / "out" / "run.json"), published);
  const auto again = testing::run_cli(resume);
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.out.find("finished and published its results"), std::string::npos) << again.out;
}

// A graph file's checkpoint block asks for checkpoints on every run; a
// resume then needs only --resume, and may take another interval (where
// and how often checkpoints go is not part of the graph's identity).
TEST(KillResume, AGraphsCheckpointBlockTakesCheckpointsAndResumeAloneGoesOn) {
  if (!plugins_built(kStreamingPlugins))
    GTEST_SKIP() << "the streaming chain's plugins are not built";
  testing::ScratchDir scratch("block");
  const fs::path dir = scratch.path();
  write_record(dir / "record.csv", 400'000);
  const std::string chain = streaming_graph(dir / "record.csv");
  testing::write_text(dir / "plain.pbtxt", chain);
  ::setenv("DRIFTFLOW_TEST_STATE", (dir / "state").c_str(), 1);
  testing::write_text(dir / "g.pbtxt",
                      chain + R"(checkpoint { dir: "${DRIFTFLOW_TEST_STATE}" every: "100ms" }
)");
  const std::vector<std::string> paced{"--set", "source.realtime=true", "--set",
                                       "source.sample_rate_hz=100000"};
  auto run = [&](const char* graph, const char* out, std::vector<std::string> extra) {
    std::vector<std::string> args{"run", (dir / graph).string(), "--out", (dir / out).string()};
    args.insert(args.end(), paced.begin(), paced.end());
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  };
  ASSERT_EQ(testing::run_cli(run("plain.pbtxt", "plain", {})).exit_code, 0);
  testing::Child child = testing::spawn_cli(run("g.pbtxt", "out", {}), dir / "first.log");
  std::mt19937 rng(std::random_device{}());
  std::uint64_t last = 0;
  ASSERT_TRUE(kill_after_own_checkpoint(child, dir / "state", 200ms, rng, last));
  const auto resumed =
      testing::run_cli(run("g.pbtxt", "out", {"--resume", "--checkpoint-every", "50ms"}));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out;
  EXPECT_NE(resumed.out.find("from checkpoint " + std::to_string(last)), std::string::npos)
      << resumed.out;
  EXPECT_EQ(published_results(dir / "out"), published_results(dir / "plain"));

  // A block that cannot be used is named with its line.
  testing::write_text(dir / "bad.pbtxt",
                      chain + "checkpoint { dir: \"x\" every: \"10parsecs\" }\n");
  const auto bad = testing::run_cli(run("bad.pbtxt", "bad", {}));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(
      bad.out.find("bad.pbtxt:" + std::to_string(std::count(chain.begin(), chain.end(), '\n') + 1) +
                   ":1: checkpoint every '10parsecs': give a time from 1ms to a year"),
      std::string::npos)
      << bad.out;
  const auto none = testing::run_cli(run("plain.pbtxt", "none", {"--resume"}));
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.out.find("--resume needs --checkpoint DIR (or a checkpoint block in the graph)"),
            std::string::npos)
      << none.out;
}

}  // namespace
}  // namespace driftflow::checkpoint_test
