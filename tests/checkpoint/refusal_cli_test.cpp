// What --checkpoint and --resume refuse, each with exit 2 (1 for a node
// that cannot take part) and a message that says what to do; nothing that
// a killed run left is lost by a refusal (docs/checkpoint.md).
#include <fstream>

#include "checkpoint/snapshot_file.hpp"
#include "checkpoint_cli.hpp"

namespace driftflow::checkpoint_test {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

class Refusal : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!plugins_built(kStreamingPlugins))
      GTEST_SKIP() << "the streaming chain's plugins are not built";
    write_record(dir() / "record.csv", 200'000);
    testing::write_text(graph(), streaming_graph(dir() / "record.csv"));
  }
  const fs::path& dir() const { return scratch_.path(); }
  fs::path graph() const { return dir() / "g.pbtxt"; }
  fs::path state() const { return dir() / "state"; }
  fs::path out() const { return dir() / "out"; }
  testing::ProcessResult run(std::vector<std::string> extra) const {
    std::vector<std::string> args{"run", graph().string(), "--out", out().string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return testing::run_cli(args);
  }
  // A checkpointed run killed after its first committed checkpoint.
  void killed_run() const {
    testing::Child child =
        testing::spawn_cli({"run", graph().string(), "--out", out().string(), "--checkpoint",
                            state().string(), "--checkpoint-every", "20ms"},
                           dir() / "killed.log");
    ASSERT_TRUE(testing::wait_until(
        [&] {
          try {
            const auto snapshot = checkpoint::read_snapshot(state());
            return snapshot && snapshot->id > 0;
          } catch (const std::exception&) {
            return false;
          }
        },
        60s))
        << testing::read_text(dir() / "killed.log");
    testing::kill_hard(child);
    const auto snapshot = checkpoint::read_snapshot(state());
    ASSERT_TRUE(snapshot && !snapshot->finished);
  }
  testing::ScratchDir scratch_{"ckpt_refusal"};
};

void expect_refused(const testing::ProcessResult& r, int code, const std::string& says) {
  EXPECT_EQ(r.exit_code, code) << r.out;
  EXPECT_NE(r.out.find(says), std::string::npos) << "expected \"" << says << "\" in:\n" << r.out;
}

TEST_F(Refusal, ResumeAndIntervalNeedACheckpointFolder) {
  expect_refused(run({"--resume"}), 2, "--resume needs --checkpoint DIR");
  expect_refused(run({"--checkpoint-every", "1s"}), 2, "--checkpoint-every needs --checkpoint DIR");
  for (const char* bad : {"0", "-1s", "abc", "10parsecs", "0.1ms", "nan"}) {
    expect_refused(run({"--checkpoint", state().string(), "--checkpoint-every", bad}), 2,
                   "give a time from 1ms to a year, such as 10s");
  }
}

TEST_F(Refusal, NothingToResume) {
  expect_refused(run({"--checkpoint", state().string(), "--resume"}), 2,
                 "holds no committed checkpoint, so there is nothing to resume");
}

TEST_F(Refusal, AnUnfinishedCheckpointIsNotOverwrittenByAFreshRun) {
  killed_run();
  const auto before = testing::read_text(state() / "checkpoint");
  expect_refused(run({"--checkpoint", state().string()}), 2,
                 "which did not finish: continue it with --resume, or remove");
  EXPECT_EQ(testing::read_text(state() / "checkpoint"), before);
}

TEST_F(Refusal, ACheckpointOfOtherParameters) {
  killed_run();
  expect_refused(run({"--checkpoint", state().string(), "--resume", "--set", "kalman.q=2e-6"}), 2,
                 "is a checkpoint of another graph or other parameters");
  // The right parameters still resume it.
  const auto resumed = run({"--checkpoint", state().string(), "--resume"});
  EXPECT_EQ(resumed.exit_code, 0) << resumed.out;
}

TEST_F(Refusal, ADamagedCheckpoint) {
  killed_run();
  {
    std::fstream file(state() / "checkpoint", std::ios::in | std::ios::out | std::ios::binary);
    file.seekp(40);
    file.put('\x7f');
  }
  expect_refused(run({"--checkpoint", state().string(), "--resume"}), 2,
                 "its SHA-256 does not match its contents");
}

TEST_F(Refusal, ARecordThatChangedSinceTheCheckpoint) {
  killed_run();
  const fs::path record = dir() / "record.csv";
  const std::string original = testing::read_text(record);
  const auto modified = fs::last_write_time(record);
  testing::write_text(record, original + "-9.8\n");
  const auto r = run({"--checkpoint", state().string(), "--resume"});
  expect_refused(r, 1, "node 'source': cannot restore its state from the checkpoint");
  EXPECT_NE(r.out.find(record.string()), std::string::npos) << r.out;
  // The killed run's output is kept: with the record as it was (same file,
  // contents and time), the run resumes and ends.
  testing::write_text(record, original);
  fs::last_write_time(record, modified);
  const auto again = run({"--checkpoint", state().string(), "--resume"});
  EXPECT_EQ(again.exit_code, 0) << again.out;
}

TEST_F(Refusal, TheKilledRunsOutputSetAsideByAnotherRun) {
  killed_run();
  // A run without checkpoints into the same folder sets the killed run's
  // staging folder aside in failed-run/.
  ASSERT_EQ(run({}).exit_code, 0);
  expect_refused(run({"--checkpoint", state().string(), "--resume"}), 2,
                 "cannot resume: the checkpoint's run");
}

TEST_F(Refusal, AFolderAnotherRunIsUsing) {
  testing::Child child =
      testing::spawn_cli({"run", graph().string(), "--out", out().string(), "--checkpoint",
                          state().string(), "--set", "source.realtime=true"},
                         dir() / "first.log");
  ASSERT_TRUE(testing::wait_until([&] { return fs::exists(state() / "checkpoint"); }, 60s));
  expect_refused(testing::run_cli({"run", graph().string(), "--out", (dir() / "other").string(),
                                   "--checkpoint", state().string()}),
                 2, "is in use by another run (one checkpoint folder per run)");
  testing::kill_hard(child);
  // Killed before its first checkpoint (10 s): nothing to resume, and a
  // fresh start may replace it.
  expect_refused(run({"--checkpoint", state().string(), "--resume"}), 2,
                 "stopped before its first one), so there is nothing to resume");
}

TEST_F(Refusal, ANodeThatCannotSaveItsState) {
  testing::write_text(dir() / "counter.pbtxt", R"(name: "c"
node { name: "src" plugin: "test_counter" output_stream: "a" param { key: "samples" value: "100" } }
node { name: "csv" plugin: "csv_sink" input_stream: "a" }
)");
  const auto r =
      testing::run_cli({"run", (dir() / "counter.pbtxt").string(), "--out", out().string(),
                        "--checkpoint", state().string(), "--plugin-path", TEST_PLUGIN_DIR});
  expect_refused(r, 1, "node 'src': cannot take part in checkpoints: plugin 'test_counter'");
}

}  // namespace
}  // namespace driftflow::checkpoint_test
