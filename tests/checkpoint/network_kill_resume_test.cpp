// A two-process capture whose processing graph is killed with SIGKILL and
// resumed ends with exactly the results of a capture never interrupted
// (docs/checkpoint.md): the receiver puts markers into the stream, the
// checkpoint saves its position, the sender keeps what the committed
// checkpoint needs, and the resumed graph is sent the rest again. The
// stream is eight times the sender's replay buffer, so only that
// retention makes the results whole.
#include <signal.h>
#include <stdlib.h>

#include <chrono>
#include <optional>
#include <random>
#include <thread>

#include "checkpoint_cli.hpp"
#include "kill_resume.hpp"

namespace driftflow::checkpoint_test {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

constexpr std::size_t kSamples = 1'000'000;
constexpr std::uint64_t kReplayBytes = 1 << 20;  // the stream is ~8 MB on the wire
// Long enough for the identifier's final fit to outlast the capture's exit.
// Under AddressSanitizer (-O1, instrumented) the fits take some 12 times
// longer, and 10^5 samples made this one test 270 s of the sanitizer run:
// a fifth of the record still outlasts the exit by seconds.
#if defined(__SANITIZE_ADDRESS__)
constexpr std::size_t kEndSamples = 20'000;
#else
constexpr std::size_t kEndSamples = 100'000;
#endif

// The capture host: the record sent at `rate_hz` in batches of 500, bound
// at $DRIFTFLOW_TEST_BIND (a port of the system's choosing, then that port
// again for a resumed capture: the graph's hash stays the same).
std::string capture_graph(const fs::path& record, int rate_hz) {
  return R"(name: "capture"
node { name: "source" plugin: "file_source" output_stream: "raw"
  param { key: "path" value: ")" +
         record.string() + R"(" }
  param { key: "sample_rate_hz" value: ")" +
         std::to_string(rate_hz) + R"(" }
  param { key: "unit" value: "m/s^2" }
  param { key: "batch_size" value: "500" } param { key: "realtime" value: "true" } }
network { stream: "raw" endpoint: "${DRIFTFLOW_TEST_BIND}" insecure: true unit: "m/s^2"
  replay_bytes: )" +
         std::to_string(kReplayBytes) + " }\n";
}

// The processing host: the stream -> `chain` (nodes reading "raw"), from
// the endpoint in $DRIFTFLOW_TEST_CAPTURE (one graph file, and one graph
// hash, for every capture the test starts).
std::string processing_graph(const std::string& chain) {
  return "name: \"processing\"\n" + chain +
         "network { stream: \"raw\" endpoint: \"${DRIFTFLOW_TEST_CAPTURE}\" insecure: true "
         "unit: \"m/s^2\" drain_timeout_ms: 1000 }\n";
}

// streaming_graph()'s chain on a stream from the network.
const char* const kStreamingChain = R"(
node { name: "center" plugin: "centering" input_stream: "raw" output_stream: "centered"
  param { key: "mode" value: "running" } param { key: "time_constant_s" value: "0.3" } }
node { name: "kalman" plugin: "ar_kalman" input_stream: "in:centered" output_stream: "out:filtered"
  param { key: "phi" value: "0.95" } param { key: "q" value: "1e-6" } param { key: "r" value: "4e-6" } }
node { name: "allan" plugin: "allan_sink" input_stream: "raw:centered" input_stream: "filtered:filtered"
  param { key: "tau" value: "octave" } }
node { name: "csv" plugin: "csv_sink" input_stream: "filtered" param { key: "report_file" value: "filtered.csv" } }
)";

// One capture per scenario: started before the processing graph's first
// run, its end checked after the last; it may be killed and resumed on
// the same port in between.
class Captures {
 public:
  Captures(const fs::path& dir, std::size_t samples, int rate_hz = 250'000)
      : dir_(dir), samples_(samples) {
    write_record(dir / "record.csv", samples);
    testing::write_text(dir / "capture.pbtxt", capture_graph(dir / "record.csv", rate_hz));
  }
  void start(const std::string& scenario, const std::vector<std::string>& extra = {}) {
    scenario_ = scenario;
    ::setenv("DRIFTFLOW_TEST_BIND", "tcp://127.0.0.1:*", 1);
    spawn(extra);
    const std::string line = testing::wait_for(child_->log, "bound at ", &*child_);
    ASSERT_FALSE(line.empty()) << testing::read_text(child_->log);
    const std::string endpoint = line.substr(std::string("bound at ").size());
    ::setenv("DRIFTFLOW_TEST_CAPTURE", endpoint.c_str(), 1);
    ::setenv("DRIFTFLOW_TEST_BIND", endpoint.c_str(), 1);
  }
  // The same capture again, on the same port (after a kill: `extra`
  // resumes it from its checkpoint).
  void restart(const std::vector<std::string>& extra) { spawn(extra); }
  testing::Child& child() { return *child_; }
  // The capture ended on its own, with every sample acknowledged and kept
  // for as long as a checkpoint needed it: nothing dropped, no gap.
  void finish(const std::string& scenario) {
    ASSERT_TRUE(child_);
    const int code = testing::wait_exit(*child_);
    const std::string log = testing::read_text(child_->log);
    child_.reset();
    ASSERT_EQ(code, 0) << log;
    EXPECT_NE(log.find("has the whole stream"), std::string::npos) << log;
    const auto sent = testing::read_json(dir_ / ("cap_" + scenario) / "network.json")["network"][0];
    EXPECT_EQ(sent["samples"].get<std::uint64_t>(), samples_);
    EXPECT_EQ(sent["dropped_oldest_messages"].get<std::uint64_t>(), 0u);
    EXPECT_EQ(log.find("no longer buffered"), std::string::npos) << log;
  }

 private:
  void spawn(const std::vector<std::string>& extra) {
    std::vector<std::string> args{"run", (dir_ / "capture.pbtxt").string(), "--out",
                                  (dir_ / ("cap_" + scenario_)).string()};
    args.insert(args.end(), extra.begin(), extra.end());
    child_.reset();
    child_.emplace(testing::spawn_cli(
        args, dir_ / ("capture_" + scenario_ + std::to_string(runs_++) + ".log")));
  }
  fs::path dir_;
  std::size_t samples_;
  std::string scenario_;
  int runs_ = 0;
  std::optional<testing::Child> child_;
};

// What the processing graph's last run received: the whole stream, no gap.
void expect_whole_stream(const fs::path& out) {
  const auto received = testing::read_json(out / "network.json")["network"][0];
  EXPECT_EQ(received["samples"].get<std::uint64_t>(), kSamples);
  EXPECT_EQ(received["gaps"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(received["lost_samples"].get<std::uint64_t>(), 0u);
}

TEST(NetworkKillResume, ProcessingGraphKilledThreeTimesEqualsAnUninterruptedCapture) {
  if (!plugins_built(kStreamingPlugins))
    GTEST_SKIP() << "the streaming chain's plugins are not built";
  testing::ScratchDir scratch("net_kill");
  const fs::path dir = scratch.path();
  Captures captures(dir, kSamples);
  testing::write_text(dir / "processing.pbtxt", processing_graph(kStreamingChain));
  KillPlan plan{3, "100ms", 300ms};
  plan.before = [&](const std::string& scenario) { captures.start(scenario); };
  plan.after = [&](const std::string& scenario) { captures.finish(scenario); };
  plan.not_compared = {"network.json"};
  kill_resume_and_compare(dir, {(dir / "processing.pbtxt").string()}, plan);
  expect_whole_stream(dir / "killed");
  const auto rows = testing::read_sink_samples(dir / "killed" / "filtered.csv");
  ASSERT_EQ(rows.size(), kSamples);
  for (std::size_t i = 0; i < rows.size(); ++i) ASSERT_EQ(rows[i].index, i);
}

// A processing chain of one sink (raw.csv) and its stream's length, for the
// tests that follow.
const char* const kCsvChain = R"(
node { name: "csv" plugin: "csv_sink" input_stream: "raw" param { key: "report_file" value: "raw.csv" } }
)";
#if defined(__SANITIZE_THREAD__)
// Its graphs run some 50 times slower: a short stream, slowly paced.
constexpr std::size_t kCsvSamples = 60'000;
#else
constexpr std::size_t kCsvSamples = 400'000;
#endif

// The receiving graph at its smallest (the stream written as it arrives),
// so that ThreadSanitizer, which builds only the file plugins, sees the
// receiver, the checkpoint coordinator and the graph's threads meet.
TEST(NetworkKillResume, AStreamWrittenAsItArrivesKilledTwiceEqualsAnUninterruptedCapture) {
  // Each killed run must outlast its kill: a resumed run gets what was
  // sent while it was down in a burst, so a run that started late can
  // publish within the kill's random delay. Under AddressSanitizer on a
  // loaded machine a process takes a second or more to start, which ate a
  // 1.6 s stream (250,000 samples/s) in CI: 4 s there, 2.7 s elsewhere.
#if defined(__SANITIZE_THREAD__)
  constexpr int kRate = 20'000;
#elif defined(__SANITIZE_ADDRESS__)
  constexpr int kRate = 100'000;
#else
  constexpr int kRate = 150'000;
#endif
  testing::ScratchDir scratch("net_csv");
  const fs::path dir = scratch.path();
  Captures captures(dir, kCsvSamples, kRate);
  testing::write_text(dir / "processing.pbtxt", processing_graph(kCsvChain));
  KillPlan plan{2, "100ms", 200ms};
  plan.before = [&](const std::string& scenario) { captures.start(scenario); };
  plan.after = [&](const std::string& scenario) { captures.finish(scenario); };
  plan.not_compared = {"network.json"};
  kill_resume_and_compare(dir, {(dir / "processing.pbtxt").string()}, plan);
  const auto rows = testing::read_sink_samples(dir / "killed" / "raw.csv");
  ASSERT_EQ(rows.size(), kCsvSamples);
  for (std::size_t i = 0; i < rows.size(); ++i) ASSERT_EQ(rows[i].index, i);
}

// SIGTERM (a host shutting down) or Ctrl-C to a checkpointing receiver
// before its senders' end of stream: what it received is less than the
// stream, so nothing is published and --resume finishes it, as for a file
// replay (docs/checkpoint.md). Before, the part received was published as
// a complete run, and --resume was refused ("finished and published").
TEST(NetworkKillResume, AReceiverStoppedBySigtermIsKeptForResumeAndFinishes) {
  // Paced so that the stream lasts seconds (4 s at 100,000 samples/s), and
  // the signal comes long before its end.
#if defined(__SANITIZE_THREAD__)
  constexpr int kRate = 20'000;
#else
  constexpr int kRate = 100'000;
#endif
  testing::ScratchDir scratch("net_term");
  const fs::path dir = scratch.path();
  Captures captures(dir, kCsvSamples, kRate);
  testing::write_text(dir / "processing.pbtxt", processing_graph(kCsvChain));
  auto run = [&](const char* out, const std::vector<std::string>& extra) {
    std::vector<std::string> args{"run", (dir / "processing.pbtxt").string(), "--out",
                                  (dir / out).string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  };
  captures.start("plain");
  const auto plain = testing::run_cli(run("plain", {}));
  ASSERT_EQ(plain.exit_code, 0) << plain.out;
  captures.finish("plain");

  captures.start("stopped");
  const std::vector<std::string> checkpointed{"--checkpoint", (dir / "state").string(),
                                              "--checkpoint-every", "100ms"};
  testing::Child child = testing::spawn_cli(run("stopped", checkpointed), dir / "first.log");
  const auto until = std::chrono::steady_clock::now() + testing::kWaitDeadline;
  while (committed_id(dir / "state") == 0 && testing::running(child) &&
         std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_GT(committed_id(dir / "state"), 0u) << testing::read_text(dir / "first.log");
  ::kill(child.pid, SIGTERM);
  EXPECT_EQ(testing::wait_exit(child), 143) << testing::read_text(dir / "first.log");
  const std::string first = testing::read_text(dir / "first.log");
  ASSERT_NE(first.find("nothing published: continue it with --resume"), std::string::npos) << first;
  EXPECT_FALSE(fs::exists(dir / "stopped" / "run.json")) << "nothing published";

  auto resume = checkpointed;
  resume.push_back("--resume");
  const auto resumed = testing::run_cli(run("stopped", resume));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out;
  captures.finish("stopped");
  expect_same_results(dir / "plain", dir / "stopped", {"network.json"});
  EXPECT_EQ(testing::read_sink_samples(dir / "stopped" / "raw.csv").size(), kCsvSamples);

  // Without checkpoints the part received is published, as partial.
  captures.start("unsaved");
  testing::Child unsaved = testing::spawn_cli(run("unsaved", {}), dir / "unsaved.log");
  ASSERT_FALSE(testing::wait_for(unsaved.log, "starting from", &unsaved).empty())
      << testing::read_text(unsaved.log);
  ::kill(unsaved.pid, SIGINT);
  EXPECT_EQ(testing::wait_exit(unsaved), 130) << testing::read_text(unsaved.log);
  const auto manifest = testing::read_json(dir / "unsaved" / "run.json");
  EXPECT_EQ(manifest["status"], "partial") << manifest.dump(1);
  ASSERT_EQ(manifest["partial"].size(), 1u) << manifest.dump(1);
  EXPECT_EQ(
      manifest["partial"][0].get<std::string>().find("stream 'raw': stopped by a signal after "),
      0u)
      << manifest.dump(1);
  EXPECT_NE(manifest["partial"][0].get<std::string>().find(
                "samples, before the end of stream of producer(s) '"),
            std::string::npos)
      << manifest.dump(1);
  EXPECT_NE(manifest["partial"][0].get<std::string>().find("/capture/raw'"), std::string::npos)
      << manifest.dump(1);  // the producer: HOST/graph/stream
}

// A local source that ends long before the network stream: no checkpoint
// can be committed after it, so the receiver tells the sender to keep
// nothing more, and a stream eight times the sender's replay buffer still
// flows to its end (the sender would otherwise wait for a commit that never
// comes).
TEST(NetworkKillResume, AStreamOutlivingALocalSourceIsNotHeldByTheSender) {
  testing::ScratchDir scratch("net_local");
  const fs::path dir = scratch.path();
  Captures captures(dir, 400'000);
  testing::write_text(dir / "processing.pbtxt", processing_graph(R"(
node { name: "csv" plugin: "csv_sink" input_stream: "raw" param { key: "report_file" value: "raw.csv" } }
node { name: "sim" plugin: "mems_sim_source" output_stream: "short"
  param { key: "sample_rate_hz" value: "100" } param { key: "samples" value: "1000" } }
node { name: "count" plugin: "null_sink" input_stream: "short" }
)"));
  captures.start("only");
  const auto r =
      testing::run_cli({"run", (dir / "processing.pbtxt").string(), "--out", (dir / "out").string(),
                        "--checkpoint", (dir / "state").string(), "--checkpoint-every", "100ms"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("no more checkpoints are taken"), std::string::npos) << r.out;
  captures.finish("only");
  EXPECT_EQ(testing::read_sink_samples(dir / "out" / "raw.csv").size(), 400'000u);
}

// Killed after the whole stream has arrived, while the identifier fits
// its models on it: the checkpoint taken just before the end covers the
// whole stream, so the resumed graph finishes without the sender, which
// was let go once that checkpoint was committed. The identifier's grid is
// ARMA(3,3): on 10^5 samples its fits take seconds, long after the capture
// has exited (a smaller one now finishes before the kill).
TEST(NetworkKillResume, KilledAfterTheEndOfStreamFinishesWithoutTheSender) {
  if (!plugins_built({"centering", "model_identifier", "ar_kalman", "allan_sink", "csv_sink"})) {
    GTEST_SKIP() << "the identification chain's plugins are not built";
  }
  testing::ScratchDir scratch("net_end");
  const fs::path dir = scratch.path();
  Captures captures(dir, kEndSamples);
  testing::write_text(dir / "processing.pbtxt", processing_graph(R"(
node { name: "center" plugin: "centering" input_stream: "raw" output_stream: "centered" }
node { name: "identify" plugin: "model_identifier" input_stream: "in:centered"
  output_stream: "out:identified" output_stream: "model:model"
  param { key: "max_p" value: "3" } param { key: "max_q" value: "3" } }
node { name: "kalman" plugin: "ar_kalman" input_stream: "in:identified" input_stream: "model:model"
  output_stream: "out:filtered" }
node { name: "csv" plugin: "csv_sink" input_stream: "filtered" param { key: "report_file" value: "filtered.csv" } }
)"));
  const std::vector<std::string> run{"run", (dir / "processing.pbtxt").string(), "--out"};
  auto with = [&](const char* out, std::vector<std::string> extra) {
    auto args = run;
    args.push_back((dir / out).string());
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  };
  captures.start("plain");
  const auto plain = testing::run_cli(with("plain", {}));
  ASSERT_EQ(plain.exit_code, 0) << plain.out;
  captures.finish("plain");

  captures.start("killed");
  const std::vector<std::string> checkpointed{"--checkpoint", (dir / "state").string(),
                                              "--checkpoint-every", "200ms"};
  testing::Child child = testing::spawn_cli(with("killed", checkpointed), dir / "first.log");
  // The end has arrived and the checkpoint before it is committed: the
  // capture, let go, ends while the identifier is still fitting.
  captures.finish("killed");
  ASSERT_TRUE(testing::running(child)) << "the processing graph ended before it could be killed:\n"
                                       << testing::read_text(dir / "first.log");
  testing::kill_hard(child);
  const std::string first = testing::read_text(dir / "first.log");
  ASSERT_NE(first.find("ended its stream after sample " + std::to_string(kEndSamples)),
            std::string::npos)
      << first;

  auto resume = checkpointed;
  resume.push_back("--resume");
  const auto resumed = testing::run_cli(with("killed", resume));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out;
  EXPECT_NE(resumed.out.find("resumed after the whole stream had arrived"), std::string::npos)
      << resumed.out;
  expect_same_results(dir / "plain", dir / "killed", {"network.json"});
}

// Both ends take checkpoints: the capture is killed twice and the
// processing graph once, each resumed, and each sample still reaches the
// results exactly once. A resumed capture goes on with its session from
// its checkpoint's sequence (the receiver skips what it already had); its
// checkpoint waits until the receiver's own covers what it sent, so even
// a receiver resumed from an older state finds the rest.
TEST(NetworkKillResume, BothEndsKilledAndResumedEqualAnUninterruptedCapture) {
  if (!plugins_built(kStreamingPlugins))
    GTEST_SKIP() << "the streaming chain's plugins are not built";
  testing::ScratchDir scratch("net_both");
  const fs::path dir = scratch.path();
  Captures captures(dir, kSamples);
  testing::write_text(dir / "processing.pbtxt", processing_graph(kStreamingChain));
  auto processing = [&](const char* out, std::vector<std::string> extra) {
    std::vector<std::string> args{"run", (dir / "processing.pbtxt").string(), "--out",
                                  (dir / out).string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  };
  captures.start("plain");
  const auto plain = testing::run_cli(processing("plain", {}));
  ASSERT_EQ(plain.exit_code, 0) << plain.out;
  captures.finish("plain");

  const unsigned seed = std::random_device{}();
  std::mt19937 rng(seed);
  SCOPED_TRACE("kill moments from seed " + std::to_string(seed));
  auto checkpointed = [](const fs::path& state, bool resume) {
    std::vector<std::string> extra{"--checkpoint", state.string(), "--checkpoint-every", "100ms"};
    if (resume) extra.push_back("--resume");
    return extra;
  };
  const fs::path capture_state = dir / "capture_state", state = dir / "state";
  captures.start("killed", checkpointed(capture_state, false));
  testing::Child receiver =
      testing::spawn_cli(processing("killed", checkpointed(state, false)), dir / "process0.log");
  std::uint64_t capture_last = 0, last = 0;
  ASSERT_TRUE(kill_after_own_checkpoint(captures.child(), capture_state, 300ms, rng, capture_last));
  captures.restart(checkpointed(capture_state, true));
  ASSERT_TRUE(kill_after_own_checkpoint(receiver, state, 300ms, rng, last));
  receiver =
      testing::spawn_cli(processing("killed", checkpointed(state, true)), dir / "process1.log");
  ASSERT_TRUE(kill_after_own_checkpoint(captures.child(), capture_state, 300ms, rng, capture_last));
  captures.restart(checkpointed(capture_state, true));
  ASSERT_EQ(testing::wait_exit(receiver), 0) << testing::read_text(dir / "process1.log");
  captures.finish("killed");

  expect_same_results(dir / "plain", dir / "killed", {"network.json"});
  expect_whole_stream(dir / "killed");
  const std::string resumed =
      testing::read_text(dir / ("capture_killed" + std::to_string(2) + ".log"));
  EXPECT_NE(resumed.find("resuming session"), std::string::npos) << resumed;
}

}  // namespace
}  // namespace driftflow::checkpoint_test
