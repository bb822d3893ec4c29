// Two driftflow processes on 127.0.0.1: a capture graph (file_source ->
// network stream) and a processing graph (network stream -> csv_sink).
// The reference is the input itself: row i of the ramp holds i * 0.25, so
// the sink's CSV must hold exactly indices 0..N-1 with those values. The
// capture graph listens on an ephemeral loopback port; the processing
// graph connects to what the sender logs as bound (link_helpers.hpp).
#include <gtest/gtest.h>

#include <regex>

#include "link_helpers.hpp"

namespace {

using namespace nettest;

// 10^6 samples, paced at 400 kHz so the receiver can be killed mid-stream;
// the whole stream fits the replay buffer, so a receiver restarted without
// a state file gets it all again from sample 0.
TEST(NetworkEndToEnd, ReceiverKilledTwiceStillGetsEverySampleOnceInOrder) {
  constexpr std::size_t kSamples = stream_samples(1000000);
  const ScratchDir dir("restart");
  Child sender =
      start_capture(dir, kSamples, paced(400000, 400), "insecure: true replay_seconds: 10");
  const std::string endpoint = bound_endpoint(sender);
  ASSERT_FALSE(endpoint.empty()) << read_text(dir / "capture.log");
  write_text(dir / "process.pbtxt", process_graph_text(endpoint, "insecure: true"));

  int mid_stream_kills = 0;
  for (int run = 0; run < 2; ++run) {
    const auto out = dir / ("run" + std::to_string(run));
    Child receiver =
        run_graph(dir / "process.pbtxt", out, dir / ("process" + std::to_string(run) + ".log"));
    // Kill once samples have reached the sink (its first 64 KiB flush).
    ASSERT_TRUE(wait_until([&] {
      return std::filesystem::exists(staged_path(out, "out.csv.tmp"));
    })) << read_text(receiver.log);
    if (running(sender)) ++mid_stream_kills;
    kill_hard(receiver);
  }
  Child receiver = run_graph(dir / "process.pbtxt", dir / "final", dir / "process_final.log");
  ASSERT_EQ(wait_exit(receiver), 0) << read_text(receiver.log);
  ASSERT_EQ(wait_exit(sender), 0) << read_text(sender.log);
  std::cout << "receiver killed mid-stream " << mid_stream_kills << " of 2 times\n";
  expect_ramp(read_sink_samples(dir / "final" / "out.csv"), 0, kSamples);
  const std::string received = read_text(dir / "final" / "network.json");
  EXPECT_EQ(json_field(received, "samples"), kSamples);
  EXPECT_EQ(json_field(received, "gaps"), 0u);
  const std::string sent = read_text(dir / "cap_out" / "network.json");
  EXPECT_EQ(json_field(sent, "samples"), kSamples);
  EXPECT_GE(json_field(sent, "retransmissions"), 1u) << sent;
}

// With a state file the restarted receiver continues from its saved
// position: the final sink holds exactly the samples from that position on.
TEST(NetworkEndToEnd, RestartedReceiverResumesFromItsStateFile) {
  constexpr std::size_t kSamples = 200000;
  const ScratchDir dir("state");
  Child sender =
      start_capture(dir, kSamples, paced(100000, 100), "insecure: true replay_seconds: 10");
  const std::string endpoint = bound_endpoint(sender);
  ASSERT_FALSE(endpoint.empty()) << read_text(dir / "capture.log");
  const auto state = dir / "position.state";
  write_text(dir / "process.pbtxt",
             process_graph_text(endpoint, "insecure: true state_file: \"" + state.string() + "\""));
  Child first = run_graph(dir / "process.pbtxt", dir / "run0", dir / "process0.log");
  ASSERT_TRUE(wait_for_file(state, &first)) << read_text(first.log);
  kill_hard(first);
  // What the killed receiver saved: "producer<TAB>session sequence sample".
  std::smatch m;
  const std::string saved = read_text(state);
  ASSERT_TRUE(std::regex_search(saved, m, std::regex("\t([0-9]+) ([0-9]+) ([0-9]+)"))) << saved;
  const std::uint64_t sample = std::stoull(m[3]);
  ASSERT_GT(sample, 0u);

  Child second = run_graph(dir / "process.pbtxt", dir / "run1", dir / "process1.log");
  ASSERT_EQ(wait_exit(second), 0) << read_text(second.log);
  ASSERT_EQ(wait_exit(sender), 0) << read_text(sender.log);
  EXPECT_NE(read_text(second.log)
                .find("resuming from the saved position, sequence " + std::string(m[2]) +
                      ", sample " + std::string(m[3])),
            std::string::npos)
      << read_text(second.log);
  expect_ramp(read_sink_samples(dir / "run1" / "out.csv"), sample, kSamples);
}

// drop_oldest with a buffer of 10 s at 100 Hz = 1000 samples and no
// receiver until the capture has ended: the first 9000 samples are gone,
// and the receiver says exactly so.
TEST(NetworkEndToEnd, OverflowIsReportedAsTheExactSampleRange) {
  constexpr std::size_t kSamples = 10000;
  const ScratchDir dir("overflow");
  Child sender = start_capture(dir, kSamples,
                               "  param { key: \"sample_rate_hz\" value: \"100\" }\n"
                               "  param { key: \"batch_size\" value: \"100\" }\n",
                               "insecure: true replay_seconds: 10 backpressure: \"drop_oldest\"");
  const std::string endpoint = bound_endpoint(sender);
  ASSERT_FALSE(endpoint.empty()) << read_text(dir / "capture.log");
  ASSERT_FALSE(wait_for(sender.log, "9000 samples so far", &sender).empty())
      << read_text(sender.log);
  write_text(dir / "process.pbtxt", process_graph_text(endpoint, "insecure: true"));
  Child receiver = run_graph(dir / "process.pbtxt", dir / "run", dir / "process.log");
  ASSERT_EQ(wait_exit(receiver), 0) << read_text(receiver.log);
  ASSERT_EQ(wait_exit(sender), 0) << read_text(sender.log);
  EXPECT_NE(read_text(receiver.log).find("lost samples [0, 9000) = 9000 samples"),
            std::string::npos)
      << read_text(receiver.log);
  expect_ramp(read_sink_samples(dir / "run" / "out.csv"), 9000, kSamples);
  const std::string received = read_text(dir / "run" / "network.json");
  EXPECT_EQ(json_field(received, "gaps"), 1u);
  EXPECT_EQ(json_field(received, "lost_samples"), 9000u);
  EXPECT_EQ(json_gap_ranges(received), (std::vector<Range>{{0, 9000}})) << received;
  // No receiver was there: every evicted sample was never sent.
  const std::string sent = read_text(dir / "cap_out" / "network.json");
  EXPECT_EQ(json_field(sent, "dropped_oldest_samples"), 9000u) << sent;
  EXPECT_EQ(json_field(sent, "dropped_oldest_unsent_samples"), 9000u) << sent;
}

// An unpaced stream of small batches: the envelopes waiting for the
// receiver travel joined, many to a wire message (protocol 1.2), and every
// sample still arrives once, in order, with the sender's and the
// receiver's counts of envelopes equal.
TEST(NetworkEndToEnd, WaitingEnvelopesTravelJoinedAndEverySampleArrivesOnce) {
  // Under ThreadSanitizer each of the small batches costs some 400 times
  // its normal time (143 s for the whole stream): a tenth of it, still
  // 2,000 batches, shows the same joining.
  constexpr std::size_t kSamples = stream_samples(200000);
  const ScratchDir dir("joined");
  ASSERT_TRUE(stream_to_end(dir, kSamples, "  param { key: \"batch_size\" value: \"10\" }\n",
                            "insecure: true"));
  expect_ramp(read_sink_samples(dir / "run" / "out.csv"), 0, kSamples);
  const std::string received = read_text(dir / "run" / "network.json");
  const std::string sent = read_text(dir / "cap_out" / "network.json");
  // 20000 batches and the end; the end is not counted as a message.
  EXPECT_EQ(json_field(received, "messages"), kSamples / 10) << received;
  EXPECT_EQ(json_field(sent, "messages"), kSamples / 10 + 1) << sent;
  EXPECT_LT(json_field(received, "wire_messages"), kSamples / 10 / 4) << received;
  EXPECT_EQ(json_field(received, "gaps"), 0u);
  EXPECT_EQ(json_field(received, "duplicates_dropped"), 0u);
}

TEST(NetworkEndToEnd, PlainTcpWithoutKeysOrInsecureIsRefusedWithTheReason) {
  const ScratchDir dir("nokeys");
  Child sender = start_capture(dir, 10, "", "");
  EXPECT_EQ(wait_exit(sender), 2) << "a graph problem, found before anything runs";
  EXPECT_NE(read_text(sender.log).find("tcp endpoint without keys"), std::string::npos)
      << read_text(sender.log);
}

}  // namespace
