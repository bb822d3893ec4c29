// A graph killed with SIGKILL at random moments and resumed from its last
// committed checkpoint each time ends with exactly the results of a run
// that was never interrupted: filtered.csv byte for byte, and every JSON
// result (allan.json's curves, kalman.json, centering.json,
// identify.json) equal value for value (docs/checkpoint.md).
#include <chrono>
#include <random>
#include <thread>

#include "checkpoint/snapshot_file.hpp"
#include "checkpoint_cli.hpp"

namespace driftflow::checkpoint_test {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

std::uint64_t committed_id(const fs::path& dir) {
  try {
    const auto snapshot = checkpoint::read_snapshot(dir);
    return snapshot && !snapshot->finished ? snapshot->id : 0;
  } catch (const std::exception&) {
    return 0;  // never: the file is replaced whole
  }
}

struct KillPlan {
  int kills = 3;
  std::string every = "100ms";
};

// Runs `graph_args` (the graph and its --set options) once uninterrupted
// into OUT/plain, then into OUT/killed with checkpoints, killed `kills`
// times at random moments and resumed, and compares what the two published.
void kill_resume_and_compare(const fs::path& scratch, const std::vector<std::string>& graph_args,
                             const KillPlan& plan) {
  const fs::path plain = scratch / "plain", killed = scratch / "killed";
  const fs::path state = scratch / "state";
  auto args = [&](const fs::path& out, std::vector<std::string> extra) {
    std::vector<std::string> all{"run"};
    all.insert(all.end(), graph_args.begin(), graph_args.end());
    all.insert(all.end(), {"--out", out.string()});
    all.insert(all.end(), extra.begin(), extra.end());
    return all;
  };
  const auto started = std::chrono::steady_clock::now();
  const auto reference = testing::run_cli(args(plain, {}));
  const auto plain_time = std::chrono::steady_clock::now() - started;
  ASSERT_EQ(reference.exit_code, 0) << reference.out;

  const unsigned seed = std::random_device{}();
  std::mt19937 rng(seed);
  SCOPED_TRACE("kill moments from seed " + std::to_string(seed));
  const auto checkpointed = {"--checkpoint", state.c_str(), "--checkpoint-every",
                             plan.every.c_str()};
  std::uint64_t last = 0;
  for (int k = 0; k < plan.kills; ++k) {
    std::vector<std::string> extra(checkpointed.begin(), checkpointed.end());
    if (k > 0) extra.push_back("--resume");
    const fs::path log = scratch / ("run" + std::to_string(k) + ".log");
    testing::Child child = testing::spawn_cli(args(killed, extra), log);
    // The first run is killed after its first checkpoint, a resumed one
    // once it has restored its nodes; each at a random moment of the rest
    // of a run (half an uninterrupted run's length at most).
    ASSERT_TRUE(testing::wait_until(
        [&] {
          const bool ready =
              k == 0 ? committed_id(state) > 0
                     : testing::read_text(log).find("resuming run") != std::string::npos;
          return ready || !testing::running(child);
        },
        120s))
        << testing::read_text(log);
    ASSERT_TRUE(testing::running(child)) << "run " << k << " ended before it could be killed:\n"
                                         << testing::read_text(log);
    std::uniform_real_distribution<double> fraction(0.0, 0.5);
    std::this_thread::sleep_for(
        std::chrono::duration_cast<std::chrono::milliseconds>(plain_time * fraction(rng)));
    ASSERT_TRUE(testing::running(child)) << "run " << k << " ended before its kill:\n"
                                         << testing::read_text(log);
    testing::kill_hard(child);
    const std::uint64_t now = committed_id(state);
    ASSERT_GE(now, last) << testing::read_text(log);
    ASSERT_GT(now, 0u) << testing::read_text(log);
    last = now;
  }
  std::vector<std::string> extra(checkpointed.begin(), checkpointed.end());
  extra.push_back("--resume");
  const auto last_run = testing::run_cli(args(killed, extra));
  ASSERT_EQ(last_run.exit_code, 0) << last_run.out;
  EXPECT_NE(last_run.out.find("from checkpoint " + std::to_string(last)), std::string::npos)
      << last_run.out;

  const auto expected = published_results(plain);
  const auto got = published_results(killed);
  ASSERT_FALSE(expected.empty());
  for (const auto& [name, text] : expected) {
    ASSERT_TRUE(got.count(name)) << name << " is missing from the resumed run";
    EXPECT_TRUE(got.at(name) == text) << name << " differs from the uninterrupted run's";
  }
  EXPECT_EQ(got.size(), expected.size());
  // The run says it was resumed, and a --resume now has nothing to do.
  const auto manifest = testing::read_json(killed / "run.json");
  EXPECT_EQ(manifest["checkpoint"]["resumed_from"].get<std::uint64_t>(), last);
  const auto again = testing::run_cli(args(killed, extra));
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.out.find("finished and published its results"), std::string::npos) << again.out;
}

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
                          {3, "100ms"});
  // The stream was cut at each kill: the csv goes on from the committed row.
  const auto rows = testing::read_sink_samples(scratch.path() / "killed" / "filtered.csv");
  ASSERT_EQ(rows.size(), 1'000'000u);
  for (std::size_t i = 0; i < rows.size(); ++i) ASSERT_EQ(rows[i].index, i);
}

TEST(KillResume, StaticDriftGraphKilledTwiceEqualsAnUninterruptedRun) {
  if (!plugins_built({"file_source", "centering", "model_identifier", "ar_kalman", "allan_sink",
                      "csv_sink"})) {
    GTEST_SKIP() << "the static-drift graph's plugins are not built";
  }
  testing::ScratchDir scratch("kill_static");
  write_record(scratch.path() / "record.csv", 200'000);
  kill_resume_and_compare(
      scratch.path(),
      {std::string(DRIFTFLOW_SOURCE_DIR) + "/graphs/static_drift.pbtxt", "--set",
       "source.path=" + (scratch.path() / "record.csv").string(), "--set", "source.realtime=true",
       "--set", "source.sample_rate_hz=200000"},
      {2, "100ms"});
}

}  // namespace
}  // namespace driftflow::checkpoint_test
