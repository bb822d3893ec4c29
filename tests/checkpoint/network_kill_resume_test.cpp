// A two-process capture whose processing graph is killed with SIGKILL and
// resumed ends with exactly the results of a capture never interrupted
// (docs/checkpoint.md): the receiver puts markers into the stream, the
// checkpoint saves its position, the sender keeps what the committed
// checkpoint needs, and the resumed graph is sent the rest again. The
// stream is eight times the sender's replay buffer, so only that
// retention makes the results whole.
#include <stdlib.h>

#include <chrono>
#include <optional>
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
constexpr std::size_t kEndSamples = 100'000;

// The capture host: the record sent at 250 kHz in batches of 500, bound
// on a port of the system's choosing.
std::string capture_graph(const fs::path& record) {
  return R"(name: "capture"
node { name: "source" plugin: "file_source" output_stream: "raw"
  param { key: "path" value: ")" +
         record.string() + R"(" }
  param { key: "sample_rate_hz" value: "250000" } param { key: "unit" value: "m/s^2" }
  param { key: "batch_size" value: "500" } param { key: "realtime" value: "true" } }
network { stream: "raw" endpoint: "tcp://127.0.0.1:*" insecure: true unit: "m/s^2"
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

// One capture process per scenario: started before the processing graph's
// first run, its end checked after the last.
class Captures {
 public:
  Captures(const fs::path& dir, std::size_t samples) : dir_(dir), samples_(samples) {
    write_record(dir / "record.csv", samples);
    testing::write_text(dir / "capture.pbtxt", capture_graph(dir / "record.csv"));
  }
  void start(const std::string& scenario) {
    const fs::path log = dir_ / ("capture_" + scenario + ".log");
    child_ = testing::spawn_cli(
        {"run", (dir_ / "capture.pbtxt").string(), "--out", (dir_ / ("cap_" + scenario)).string()},
        log);
    const std::string line = testing::wait_for(log, "bound at ", &*child_);
    ASSERT_FALSE(line.empty()) << testing::read_text(log);
    ::setenv("DRIFTFLOW_TEST_CAPTURE", line.substr(std::string("bound at ").size()).c_str(), 1);
  }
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
  fs::path dir_;
  std::size_t samples_;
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

// Killed after the whole stream has arrived, while the identifier fits
// its models on it: the checkpoint taken just before the end covers the
// whole stream, so the resumed graph finishes without the sender, which
// was let go once that checkpoint was committed.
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
  param { key: "max_p" value: "2" } param { key: "max_q" value: "1" } }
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
  auto expected = published_results(dir / "plain");
  auto got = published_results(dir / "killed");
  expected.erase("network.json");
  got.erase("network.json");
  ASSERT_FALSE(expected.empty());
  EXPECT_EQ(got, expected);
}

}  // namespace
}  // namespace driftflow::checkpoint_test
