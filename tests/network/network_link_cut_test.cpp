// The network link between a capture and a processing process cut and
// restored mid-stream, by a TCP proxy in this test (tcp_proxy.hpp) that
// stands between them: the receiver connects to the proxy, the proxy to
// the sender's bound port. A cut resets both TCP connections (bytes inside
// the proxy are lost, as on a dead link) and refuses new ones until the
// test restores the link. The reference is the input ramp itself: row i
// holds i * 0.25.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "link_helpers.hpp"
#include "tcp_proxy.hpp"

namespace {

using namespace nettest;

// Each sample is at least one 8-byte double on the wire, so N samples are
// at least 8 N bytes: a first cut at 2 N bytes lands inside the stream.
constexpr std::uint64_t kMinBytesPerSample = 8;

void expect_exact_ramp(const std::vector<Row>& rows, std::uint64_t total) {
  ASSERT_EQ(rows.size(), total);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].index != i || rows[i].value != static_cast<double>(i) * 0.25) {
      FAIL() << "row " << i << ": index " << rows[i].index << " value " << rows[i].value
             << ", expected index " << i << " value " << static_cast<double>(i) * 0.25;
    }
  }
}

// Waits (bounded) until the proxy has made its `n`th cut.
bool wait_cuts(const TcpProxy& proxy, int n, const Child& receiver) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (proxy.cuts() < n) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    if (!running(receiver)) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

// The processing graph (DIR/process.pbtxt) connected through the proxy:
// output in DIR/run, log in DIR/process.log.
Child start_receiver_through(const TcpProxy& proxy, const std::filesystem::path& dir) {
  write_text(
      dir / "process.pbtxt",
      process_graph_text("tcp://127.0.0.1:" + std::to_string(proxy.port()), "insecure: true"));
  return run_graph(dir / "process.pbtxt", dir / "run", dir / "process.log");
}

TEST(NetworkLinkCut, LinkCutTwiceMidStreamStillDeliversEverySampleOnceInOrder) {
  // The first cut (at 2 N bytes) must come after the receiver holds data,
  // i.e. after the first wire message, which may join envelopes up to
  // 256 KiB (docs/network.md): at least 250000 samples, also under TSan.
  constexpr std::uint64_t kSamples = std::max<std::uint64_t>(stream_samples(1000000), 250000);
  const ScratchDir dir("link_cut");
  // Unpaced: the sender's replay buffer (64 MiB) holds the whole stream,
  // so under `block` nothing may be lost however long the outage.
  Child sender = start_capture(dir, kSamples, "  param { key: \"batch_size\" value: \"500\" }\n",
                               "insecure: true");
  const std::string endpoint = bound_endpoint(sender);
  ASSERT_FALSE(endpoint.empty()) << read_text(dir / "capture.log");
  TcpProxy proxy(port_of(endpoint));
  proxy.cut_after(2 * kMinBytesPerSample / 8 * kSamples);
  Child receiver = start_receiver_through(proxy, dir);
  ASSERT_TRUE(wait_cuts(proxy, 1, receiver)) << read_text(receiver.log);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // outage: reconnects refused
  // The second cut counts from where the first landed (a bursting sender
  // may have passed far beyond its threshold first): half of what must
  // still cross, at least, so the receiver holds new data before it.
  const std::uint64_t at_first_cut = proxy.down_bytes();
  const std::uint64_t still_to_cross = kMinBytesPerSample * kSamples > at_first_cut
                                           ? kMinBytesPerSample * kSamples - at_first_cut
                                           : 0;
  ASSERT_GT(still_to_cross, 0u) << "the first cut came after the whole stream had crossed";
  proxy.cut_after(at_first_cut + still_to_cross / 2);
  proxy.restore();
  ASSERT_TRUE(wait_cuts(proxy, 2, receiver)) << read_text(receiver.log);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  proxy.restore();

  ASSERT_EQ(wait_exit(receiver, std::chrono::seconds(60)), 0) << read_text(receiver.log);
  ASSERT_EQ(wait_exit(sender, std::chrono::seconds(30)), 0) << read_text(sender.log);
  expect_exact_ramp(read_sink_samples(dir / "run" / "out.csv"), kSamples);
  const std::string received = read_text(dir / "run" / "network.json");
  EXPECT_EQ(json_field(received, "samples"), kSamples) << received;
  EXPECT_EQ(json_field(received, "gaps"), 0u) << received;
  EXPECT_EQ(json_field(received, "lost_samples"), 0u) << received;
  // Each cut came after the receiver held data, so each return is a reconnect.
  EXPECT_GE(json_field(received, "reconnects"), 2u) << received;
  EXPECT_GE(proxy.accepted(), 3);
  const std::string sent = read_text(dir / "cap_out" / "network.json");
  EXPECT_EQ(json_field(sent, "samples"), kSamples) << sent;
  std::cout << "proxy: " << proxy.accepted() << " connections, " << proxy.down_bytes()
            << " bytes towards the receiver; sender: " << json_field(sent, "retransmissions")
            << " retransmissions; receiver: " << json_field(received, "duplicates_dropped")
            << " duplicates dropped\n";
}

// drop_oldest with a replay buffer of 0.02 s at 200 kHz (4000 samples):
// the link stays cut until the sender has evicted unacknowledged messages.
// Every range the receiver reports lost is exactly a range missing from
// its CSV, and the lost count in network.json is their sum. (The sender
// starts before the receiver is there, so the stream's head is usually a
// gap too, reported from the header's stream_first_sample.)
TEST(NetworkLinkCut, DropOldestGapAcrossACutEqualsTheSamplesMissingFromTheSink) {
#if defined(__SANITIZE_THREAD__)
  GTEST_SKIP() << "needs a receiver that keeps up with a 200 kHz paced stream until the cut; "
                  "under ThreadSanitizer the whole stream is evicted first";
#endif
  constexpr std::uint64_t kSamples = 300000;
  const ScratchDir dir("link_cut_drop");
  Child sender = start_capture(dir, kSamples, paced(200000, 200),
                               "insecure: true replay_seconds: 0.02 backpressure: "
                               "\"drop_oldest\"");
  const std::string endpoint = bound_endpoint(sender);
  ASSERT_FALSE(endpoint.empty()) << read_text(dir / "capture.log");
  TcpProxy proxy(port_of(endpoint));
  proxy.cut_after(kMinBytesPerSample * kSamples / 4);
  Child receiver = start_receiver_through(proxy, dir);
  ASSERT_TRUE(wait_cuts(proxy, 1, receiver)) << read_text(receiver.log);
  // The outage outlasts the buffer: wait for the sender to say it evicted.
  const std::size_t log_before = read_text(sender.log).size();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (read_text(sender.log).find("replay buffer full", log_before) == std::string::npos) {
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "the sender never evicted\n"
                                                          << read_text(sender.log);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  // That line may count evictions from before the cut (see below); stay
  // cut long enough (60000 samples at the nominal rate) to evict unsent ones.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  proxy.restore();

  ASSERT_EQ(wait_exit(receiver, std::chrono::seconds(60)), 0) << read_text(receiver.log);
  ASSERT_EQ(wait_exit(sender, std::chrono::seconds(30)), 0) << read_text(sender.log);
  const auto rows = read_sink_samples(dir / "run" / "out.csv");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ASSERT_TRUE(i == 0 || rows[i].index > rows[i - 1].index)
        << "row " << i << ": index " << rows[i].index << " after " << rows[i - 1].index;
    ASSERT_EQ(rows[i].value, static_cast<double>(rows[i].index) * 0.25) << "row " << i;
  }
  const std::string log = read_text(receiver.log);
  const auto reported = reported_gaps(log);
  const auto missing = missing_ranges(rows, kSamples);
  ASSERT_FALSE(missing.empty()) << "the outage lost nothing\n" << log;
  EXPECT_EQ(reported, missing) << log;
  EXPECT_EQ(json_gap_ranges(read_text(dir / "run" / "network.json")), missing);
  std::uint64_t lost = 0;
  for (const auto& r : missing) lost += r.end - r.first;
  const std::string received = read_text(dir / "run" / "network.json");
  EXPECT_EQ(json_field(received, "gaps"), missing.size()) << received;
  EXPECT_EQ(json_field(received, "lost_samples"), lost) << received;
  EXPECT_EQ(json_field(received, "samples"), kSamples - lost) << received;
  // The sender's two bounds hold the receiver's exact account: what was
  // lost was evicted unacknowledged (some of that may have arrived before
  // its acknowledgement left), and includes all it evicted unsent.
  const std::string sent = read_text(dir / "cap_out" / "network.json");
  EXPECT_GE(json_field(sent, "dropped_oldest_samples"), lost) << sent;
  EXPECT_LE(json_field(sent, "dropped_oldest_unsent_samples"), lost) << sent;
  std::cout << missing.size() << " gap(s), " << lost << " samples lost; sender evicted "
            << json_field(sent, "dropped_oldest_samples") << " unacknowledged samples, "
            << json_field(sent, "dropped_oldest_unsent_samples") << " of them unsent\n";
}

}  // namespace
