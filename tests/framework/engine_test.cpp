// The engine: end of stream through chains, fan-out, failures, stop.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <thread>

#include "driftflow/run_thread.hpp"
#include "test_support.hpp"

namespace driftflow {
namespace {

std::vector<double> first_column(const std::filesystem::path& file) {
  std::vector<double> out;
  for (const auto& row : testing::read_sink_csv(file)) out.push_back(row.at(0));
  return out;
}

std::vector<double> counting(std::size_t n) {
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<double>(i);
  return out;
}

TEST(Engine, EndOfStreamFlowsThroughAChainAndEverySampleArrivesInOrder) {
  const testing::ScratchDir dir("chain");
  const auto result = testing::run_text(R"(
name: "chain"
node { name: "src" plugin: "test_counter" output_stream: "a"
       param { key: "samples" value: "10007" } param { key: "batch_size" value: "100" } }
node { name: "f1" plugin: "test_fault" input_stream: "a" output_stream: "b" }
node { name: "f2" plugin: "test_fault" input_stream: "b" output_stream: "c" }
node { name: "sink" plugin: "csv_sink" input_stream: "c" param { key: "report_file" value: "c.csv" } }
)",
                                        dir);
  ASSERT_EQ(result.exit_code, 0) << result.error;
  EXPECT_EQ(first_column(dir / "c.csv"), counting(10007));
}

// A graph of 30 nodes needs no 30 threads: single-input nodes run on the
// thread of their source, so a chain and a fan-out of 28 filters and
// sinks use one thread, and a node that reads two streams one more.
TEST(Engine, ThirtyNodesRunOnTheThreadsOfTheirSources) {
  const testing::ScratchDir dir("thirty");
  std::string chain = R"(
node { name: "src" plugin: "test_counter" output_stream: "s0"
       param { key: "samples" value: "20011" } param { key: "batch_size" value: "64" } }
)";
  for (int i = 0; i < 28; ++i) {
    chain += "node { name: \"f" + std::to_string(i) +
             "\" plugin: \"test_fault\" input_stream: \"s" + std::to_string(i) +
             "\" output_stream: \"s" + std::to_string(i + 1) + "\" }\n";
  }
  chain += R"(node { name: "sink" plugin: "csv_sink" input_stream: "s28"
       param { key: "report_file" value: "chain.csv" } })";
  const auto linear = testing::run_text(chain, dir);
  ASSERT_EQ(linear.exit_code, 0) << linear.error;
  EXPECT_EQ(linear.threads, 1u);
  EXPECT_EQ(first_column(dir / "chain.csv"), counting(20011));

  std::string fan = R"(
node { name: "src" plugin: "test_counter" output_stream: "a"
       param { key: "samples" value: "5003" } param { key: "batch_size" value: "64" } }
)";
  for (int i = 0; i < 28; ++i) {
    fan +=
        "node { name: \"sink" + std::to_string(i) +
        "\" plugin: \"null_sink\" input_stream: \"a\" param { key: \"quiet\" value: \"true\" } }\n";
  }
  fan += R"(node { name: "last" plugin: "csv_sink" input_stream: "a"
       param { key: "report_file" value: "fan.csv" } })";
  const auto wide = testing::run_text(fan, dir);
  ASSERT_EQ(wide.exit_code, 0) << wide.error;
  EXPECT_EQ(wide.threads, 1u);
  EXPECT_EQ(first_column(dir / "fan.csv"), counting(5003));
}

TEST(Engine, FanOutGivesEveryConsumerEveryMessage) {
  const testing::ScratchDir dir("fanout");
  const auto result = testing::run_text(R"(
node { name: "src" plugin: "test_counter" output_stream: "a"
       param { key: "samples" value: "5000" } param { key: "batch_size" value: "7" } }
node { name: "left" plugin: "csv_sink" input_stream: "a" param { key: "report_file" value: "l.csv" } }
node { name: "mid" plugin: "test_fault" input_stream: "a" output_stream: "b" }
node { name: "right" plugin: "csv_sink" input_stream: "b" param { key: "report_file" value: "r.csv" } }
)",
                                        dir);
  ASSERT_EQ(result.exit_code, 0) << result.error;
  EXPECT_EQ(first_column(dir / "l.csv"), counting(5000));
  EXPECT_EQ(first_column(dir / "r.csv"), counting(5000));
}

TEST(Engine, AFailingMiddleNodeStopsTheGraphAndIsNamed) {
  const testing::ScratchDir dir("fail");
  const auto result = testing::run_text(R"(
node { name: "src" plugin: "test_counter" output_stream: "a"
       param { key: "samples" value: "100000000" } param { key: "batch_size" value: "10" } }
node { name: "broken" plugin: "test_fault" input_stream: "a" output_stream: "b"
       param { key: "fail_in" value: "batch" } param { key: "after" value: "500" } }
node { name: "sink" plugin: "null_sink" input_stream: "b" param { key: "quiet" value: "true" } }
)",
                                        dir);
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_EQ(result.failed_node, "broken");
  EXPECT_EQ(result.error, "node 'broken': injected fault after 510 samples");
}

TEST(Engine, ConstructorAndEndOfStreamFaultsAreNamed) {
  for (const std::string where : {"constructor", "finish"}) {
    const testing::ScratchDir dir(where);
    const auto result = testing::run_text(R"(
node { name: "src" plugin: "test_counter" output_stream: "a" }
node { name: "bad" plugin: "test_fault" input_stream: "a" output_stream: "b"
       param { key: "fail_in" value: ")" + where +
                                              R"(" } }
node { name: "sink" plugin: "csv_sink" input_stream: "b" }
)",
                                          dir);
    EXPECT_EQ(result.exit_code, 1) << where;
    EXPECT_EQ(result.failed_node, "bad") << where;
    EXPECT_NE(result.error.find("injected fault"), std::string::npos) << result.error;
    EXPECT_FALSE(std::filesystem::exists(dir / "sink.csv"))
        << "no complete-looking result after a failure (" << where << ")";
  }
}

// A run into `dir` that stops when `stop` is set, with its log dropped.
RunOptions quiet_stoppable_run(const std::filesystem::path& dir, const std::atomic<int>& stop) {
  RunOptions options;
  options.output_dir = dir;
  options.stop_signal = &stop;
  options.log = [](const std::string&) {};
  return options;
}

TEST(Engine, StopRequestDrainsAndLetsTheSinkWrite) {
  const testing::ScratchDir dir("stop");
  const Registry registry = testing::test_registry();
  const auto graph = resolve_graph(parse_graph_text(R"(
node { name: "src" plugin: "test_counter" output_stream: "a"
       param { key: "samples" value: "1000000000" } param { key: "sleep_ms" value: "1" } }
node { name: "sink" plugin: "csv_sink" input_stream: "a" param { key: "report_file" value: "a.csv" } }
)",
                                                    "stop.pbtxt"),
                                   registry);
  std::atomic<int> stop{0};
  const RunOptions options = quiet_stoppable_run(dir, stop);
  // Stops once the sink has opened its file, or at the deadline: a run
  // that never gets there must fail the test, not wait for ever.
  std::atomic<bool> sink_opened{false};
  std::thread stopper([&] {
    sink_opened = testing::wait_until([&] { return std::filesystem::exists(dir / "a.csv.tmp"); });
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    stop = 15;
  });
  const auto result = run_graph(graph, options);
  stopper.join();
  EXPECT_TRUE(sink_opened) << "the sink never opened " << (dir / "a.csv.tmp");
  EXPECT_EQ(result.exit_code, 128 + 15);
  const auto values = first_column(dir / "a.csv");
  ASSERT_FALSE(values.empty());
  EXPECT_EQ(values, counting(values.size())) << "what was produced arrived whole, in order";
}

// A stop signal that lands on a worker interrupts its system call (ZeroMQ
// reports EINTR as an error) and fails the run instead of stopping it: the
// run's threads take none, the thread that started the run takes them all.
TEST(Engine, NoThreadOfARunTakesTheStopSignals) {
  const testing::StopSignalsTaken taken;
  const testing::ScratchDir dir("masks");
  const Registry registry = testing::test_registry();
  const auto graph = resolve_graph(parse_graph_text(R"(
node { name: "src" plugin: "test_counter" output_stream: "a"
       param { key: "samples" value: "1000000000" } param { key: "sleep_ms" value: "1" } }
node { name: "other" plugin: "test_counter" output_stream: "b"
       param { key: "samples" value: "1000000000" } param { key: "sleep_ms" value: "1" } }
node { name: "sink" plugin: "csv_sink" input_stream: "a" param { key: "report_file" value: "a.csv" } }
node { name: "sink_b" plugin: "csv_sink" input_stream: "b" param { key: "report_file" value: "b.csv" } }
)",
                                                    "masks.pbtxt"),
                                   registry);
  std::atomic<int> stop{0};
  const RunOptions options = quiet_stoppable_run(dir, stop);
  const long runner = testing::this_thread_id();
  std::atomic<long> watcher{0};
  testing::ThreadMasks during;
  bool running = false;
  std::thread stopper([&] {
    watcher = testing::this_thread_id();
    // Both workers have run (each sink opened its file) and the thread that
    // started them has left the start-up, where it too holds the signals.
    const auto started = [&] {
      const auto masks = testing::thread_masks(SIGTERM);
      return std::filesystem::exists(dir / "a.csv.tmp") &&
             std::filesystem::exists(dir / "b.csv.tmp") &&
             std::find(masks.taking.begin(), masks.taking.end(), runner) != masks.taking.end();
    };
    running = testing::wait_until(started);
    for (int signal : kStopSignals) {
      const auto masks = testing::thread_masks(signal);
      if (signal == SIGTERM) during = masks;
      for (long tid : masks.taking) {
        EXPECT_TRUE(tid == runner || tid == watcher)
            << "thread " << tid << " of the run takes signal " << signal;
      }
    }
    stop = 15;
  });
  const auto result = run_graph(graph, options);
  stopper.join();
  ASSERT_TRUE(running) << "the run never got going";
  EXPECT_EQ(result.exit_code, 128 + 15) << result.error;
  EXPECT_GE(result.threads, 2u);
  EXPECT_GE(during.blocking.size(), result.threads) << "the masks were read while the run ran";
}

}  // namespace
}  // namespace driftflow
