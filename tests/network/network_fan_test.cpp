// Fan-out (one capture stream to two processing graphs) and fan-in (two
// capture graphs into one processing graph), as separate processes on
// loopback: every receiver gets every sample of every producer, once.
#include <gtest/gtest.h>

#include <map>

#include "link_helpers.hpp"

namespace {

using namespace nettest;

constexpr std::uint64_t kSamples = 20000;

// Each index of [0, kSamples) `times` times, with the ramp's value.
void expect_each_index(const std::vector<Row>& rows, int times) {
  ASSERT_EQ(rows.size(), kSamples * static_cast<std::uint64_t>(times));
  std::map<std::uint64_t, int> seen;
  for (const auto& row : rows) {
    ASSERT_EQ(row.value, static_cast<double>(row.index) * 0.25) << "index " << row.index;
    ++seen[row.index];
  }
  ASSERT_EQ(seen.size(), kSamples);
  for (const auto& [index, count] : seen) ASSERT_EQ(count, times) << "index " << index;
}

TEST(NetworkFan, OneCaptureStreamReachesTwoProcessingGraphsWhole) {
  const ScratchDir dir("fan_out");
  // receivers: 2 — the capture waits until both have acknowledged the end;
  // its replay buffer holds the whole stream, so the receiver that comes
  // second still finds sample 0.
  Child sender =
      start_capture(dir, kSamples, "", "insecure: true receivers: 2 replay_seconds: 100000");
  const std::string endpoint = bound_endpoint(sender);
  ASSERT_FALSE(endpoint.empty()) << read_text(dir / "capture.log");
  std::vector<Child> receivers;
  for (const std::string name : {"a", "b"}) {
    write_text(dir / ("process_" + name + ".pbtxt"),
               process_graph_text(endpoint, "insecure: true peer_id: \"process-" + name + "\""));
    receivers.push_back(run_graph(dir / ("process_" + name + ".pbtxt"), dir / ("run_" + name),
                                  dir / (name + ".log")));
  }
  for (Child& receiver : receivers) {
    ASSERT_EQ(wait_exit(receiver, std::chrono::seconds(60)), 0) << read_text(receiver.log);
  }
  ASSERT_EQ(wait_exit(sender, std::chrono::seconds(30)), 0) << read_text(sender.log);
  for (const std::string name : {"a", "b"}) {
    SCOPED_TRACE("receiver " + name);
    expect_each_index(read_sink_samples(dir / ("run_" + name) / "out.csv"), 1);
    EXPECT_NE(read_text(sender.log).find("receiver 'process-" + name + "' has the whole stream"),
              std::string::npos)
        << read_text(sender.log);
  }
}

TEST(NetworkFan, TwoCaptureGraphsIntoOneProcessingGraphKeepTheirProducerIds) {
  const ScratchDir dir("fan_in");
  write_ramp_csv(dir / "in.csv", kSamples);
  // The processing graph binds and waits for two producers' ends.
  write_text(dir / "process.pbtxt",
             process_graph_text("tcp://127.0.0.1:*", "mode: BIND insecure: true producers: 2"));
  Child receiver = run_graph(dir / "process.pbtxt", dir / "run", dir / "process.log");
  const std::string endpoint = bound_endpoint(receiver);
  ASSERT_FALSE(endpoint.empty()) << read_text(receiver.log);
  std::vector<Child> senders;
  for (const std::string name : {"east", "west"}) {
    write_text(dir / ("capture_" + name + ".pbtxt"),
               capture_graph_text(dir / "in.csv", "", endpoint,
                                  "mode: CONNECT insecure: true peer_id: \"" + name + "\""));
    senders.push_back(run_graph(dir / ("capture_" + name + ".pbtxt"), dir / ("cap_" + name),
                                dir / (name + ".log")));
  }
  ASSERT_EQ(wait_exit(receiver, std::chrono::seconds(60)), 0) << read_text(receiver.log);
  for (Child& sender : senders)
    ASSERT_EQ(wait_exit(sender, std::chrono::seconds(30)), 0) << read_text(sender.log);
  expect_each_index(read_sink_samples(dir / "run" / "out.csv"), 2);
  const std::string log = read_text(receiver.log);
  for (const std::string name : {"east", "west"}) {
    EXPECT_NE(log.find("producer '" + name + "' ended its stream after sample 20000"),
              std::string::npos)
        << log;
  }
  EXPECT_EQ(json_field(read_text(dir / "run" / "network.json"), "samples"), 2 * kSamples);
}

}  // namespace
