// A hand-made network peer (written from docs/network.md, not from our
// sender) that does the handshake correctly and then misbehaves: garbage
// header frames, a truncated or hostile Envelope, one oversized message.
// The receiving driftflow process must drop what it cannot parse, stop with
// a clear error when the payload is unusable, and never crash.
// Version and key refusals: tests/network/network_peer_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <zmq.hpp>

#include "driftflow/messages.pb.h"
#include "driftflow/wire.pb.h"
#include "test_support.hpp"

namespace {

using driftflow::wire::WireHeader;
using namespace driftflow::testing;

zmq::message_t bytes_frame(const std::string& bytes) {
  return zmq::message_t(bytes.data(), bytes.size());
}

// The bound side of one stream, speaking as its sender.
class FakeSender {
 public:
  FakeSender() : router_(context_, zmq::socket_type::router) {
    router_.set(zmq::sockopt::linger, 0);
    router_.bind("tcp://127.0.0.1:*");
    endpoint_ = router_.get(zmq::sockopt::last_endpoint);
  }
  const std::string& endpoint() const { return endpoint_; }

  // Waits for the receiver's HELLO and answers WELCOME.
  bool handshake() {
    zmq::pollitem_t item{router_.handle(), 0, ZMQ_POLLIN, 0};
    zmq::poll(&item, 1, std::chrono::seconds(15));
    if ((item.revents & ZMQ_POLLIN) == 0) return false;
    zmq::message_t body;
    (void)router_.recv(peer_);
    (void)router_.recv(body);
    WireHeader hello;
    if (!hello.ParseFromArray(body.data(), static_cast<int>(body.size()))) return false;
    if (hello.kind() != WireHeader::HELLO) return false;
    WireHeader welcome = header(WireHeader::WELCOME);
    welcome.set_role(WireHeader::SENDER);
    send({welcome.SerializeAsString()});
    return true;
  }

  WireHeader header(WireHeader::Kind kind) const {
    WireHeader h;
    h.set_protocol_major(1);
    h.set_protocol_minor(0);
    h.set_kind(kind);
    h.set_stream("raw");
    h.set_producer_id("hostile-peer");
    h.set_session(4242);
    return h;
  }

  // DATA sequence `seq` carrying `payload` (an Envelope, or not).
  void data(std::uint64_t seq, std::uint64_t first_sample, std::uint64_t samples,
            const std::string& payload, bool end = false) {
    WireHeader h = header(WireHeader::DATA);
    h.set_sequence(seq);
    h.set_first_sample(first_sample);
    h.set_samples(samples);
    h.set_end(end);
    send({h.SerializeAsString(), payload});
  }

  // The next message from the receiver within `ms`: its header.
  std::optional<WireHeader> next(int ms) {
    zmq::pollitem_t item{router_.handle(), 0, ZMQ_POLLIN, 0};
    zmq::poll(&item, 1, std::chrono::milliseconds(ms));
    if ((item.revents & ZMQ_POLLIN) == 0) return std::nullopt;
    zmq::message_t id;
    zmq::message_t body;
    (void)router_.recv(id);
    (void)router_.recv(body);
    while (body.more()) {
      zmq::message_t rest;
      (void)router_.recv(rest);
      if (!rest.more()) break;
    }
    WireHeader h;
    h.ParseFromArray(body.data(), static_cast<int>(body.size()));
    return h;
  }

  void send(const std::vector<std::string>& frames) {
    zmq::message_t id;
    id.copy(peer_);
    router_.send(id, zmq::send_flags::sndmore);
    for (std::size_t i = 0; i < frames.size(); ++i) {
      router_.send(bytes_frame(frames[i]),
                   i + 1 < frames.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
    }
  }

 private:
  zmq::context_t context_;
  zmq::socket_t router_;
  zmq::message_t peer_;
  std::string endpoint_;
};

std::string batch_envelope(std::uint64_t first, std::size_t samples) {
  driftflow::msg::Envelope e;
  e.set_sequence(0);  // the receiver renumbers
  auto* b = e.mutable_batch();
  b->set_channels(1);
  b->set_sample_rate_hz(100);
  b->set_first_index(first);
  for (std::size_t i = 0; i < samples; ++i) b->add_values(static_cast<double>(first + i));
  return e.SerializeAsString();
}

std::string end_envelope(std::uint64_t samples) {
  driftflow::msg::Envelope e;
  e.mutable_end()->set_samples(samples);
  return e.SerializeAsString();
}

// A receiving graph: the stream "raw" from the fake sender into a sink.
// The fake sender never confirms the end (BYE): the receiver waits 500 ms.
Child start_receiver(const std::filesystem::path& dir, const std::string& endpoint,
                     const std::string& sink, int drain_timeout_ms = 500) {
  const std::string param =
      sink == "csv_sink" ? " param { key: \"report_file\" value: \"r.csv\" }" : "";
  write_text(dir / "rx.pbtxt",
             "name: \"rx\"\nnode { name: \"sink\" plugin: \"" + sink + "\" input_stream: \"raw\"" +
                 param + " }\nnetwork { stream: \"raw\" endpoint: \"" + endpoint +
                 "\" insecure: true drain_timeout_ms: " + std::to_string(drain_timeout_ms) +
                 " }\n");
  return spawn_cli({"run", (dir / "rx.pbtxt").string(), "--out", (dir / "out").string()},
                   dir / "rx.log");
}

TEST(HostilePeer, GarbageHeaderFramesAreDroppedAndTheStreamStillCompletes) {
  const ScratchDir dir("hostile_headers");
  FakeSender sender;
  Child rx = start_receiver(dir, sender.endpoint(), "csv_sink");
  ASSERT_TRUE(sender.handshake()) << read_text(rx.log);
  // Undecodable header frames: a length beyond the frame, a bad varint,
  // an empty frame, a frame of 0xFF.
  for (int i = 0; i < 50; ++i) {
    sender.send({std::string("\x1a\x7f", 2)});
    sender.send({std::string("\x08\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff", 11), "x"});
    sender.send({std::string(100, '\xff')});
  }
  for (std::uint64_t s = 0; s < 3; ++s) sender.data(s, s * 100, 100, batch_envelope(s * 100, 100));
  sender.data(3, 300, 0, end_envelope(300), true);
  ASSERT_EQ(wait_exit(rx), 0) << read_text(rx.log);
  // This sender never says BYE (as one of protocol 1.0): the receiver waits
  // its drain timeout, says so, and still exits 0 with every sample.
  EXPECT_NE(read_text(rx.log).find("1 sender(s) did not confirm the acknowledgement of their end "
                                   "of stream within 500 ms"),
            std::string::npos)
      << read_text(rx.log);
  const auto rows = read_sink_samples(dir / "out" / "r.csv");
  ASSERT_EQ(rows.size(), 300u) << read_text(rx.log);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].index, i);
    ASSERT_EQ(rows[i].value, static_cast<double>(i));
  }
}

// A sender that does not confirm the end at once: the receiver repeats
// its final acknowledgement, and leaves as soon as BYE comes, long before
// its drain timeout (10 s here).
TEST(HostilePeer, ReceiverRepeatsItsFinalAcknowledgementUntilTheSenderSaysBye) {
  const ScratchDir dir("hostile_late_bye");
  FakeSender sender;
  Child rx = start_receiver(dir, sender.endpoint(), "csv_sink", 10000);
  ASSERT_TRUE(sender.handshake()) << read_text(rx.log);
  for (std::uint64_t s = 0; s < 3; ++s) sender.data(s, s * 100, 100, batch_envelope(s * 100, 100));
  sender.data(3, 300, 0, end_envelope(300), true);
  int final_acks = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (final_acks < 3 && std::chrono::steady_clock::now() < until) {
    const auto h = sender.next(1000);
    if (h && h->kind() == WireHeader::ACK && h->next_sequence() == 4) ++final_acks;
  }
  EXPECT_EQ(final_acks, 3) << read_text(rx.log);
  EXPECT_TRUE(running(rx)) << "no BYE yet: the receiver waits\n" << read_text(rx.log);
  const auto bye_sent = std::chrono::steady_clock::now();
  sender.send({sender.header(WireHeader::BYE).SerializeAsString()});
  ASSERT_EQ(wait_exit(rx), 0) << read_text(rx.log);
  EXPECT_LT(std::chrono::steady_clock::now() - bye_sent, std::chrono::seconds(5));
  EXPECT_EQ(read_text(rx.log).find("did not confirm"), std::string::npos) << read_text(rx.log);
  EXPECT_EQ(read_sink_samples(dir / "out" / "r.csv").size(), 300u);
}

TEST(HostilePeer, TruncatedEnvelopeStopsTheGraphAndKeepsWhatCameBefore) {
  const ScratchDir dir("hostile_truncated");
  FakeSender sender;
  Child rx = start_receiver(dir, sender.endpoint(), "csv_sink");
  ASSERT_TRUE(sender.handshake()) << read_text(rx.log);
  sender.data(0, 0, 100, batch_envelope(0, 100));
  const std::string whole = batch_envelope(100, 100);
  const std::string cut = whole.substr(0, whole.size() / 2);
  sender.data(1, 100, 100, cut);
  EXPECT_EQ(wait_exit(rx), 1) << read_text(rx.log);
  const std::string log = read_text(rx.log);
  // The receiver passes the bytes on as they arrived: the sink's input
  // names their exact size.
  EXPECT_NE(log.find("failed: node 'sink': input 'in' (stream 'raw'): undecodable message of " +
                     std::to_string(cut.size()) + " bytes"),
            std::string::npos)
      << log;
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "r.csv"));
  const auto rows = read_sink_samples(dir / "out" / "failed-run" / "r.csv.partial");
  EXPECT_EQ(rows.size(), 100u) << "the first, good message is kept";
}

// A stream is finite where it enters the graph: a NaN or an infinity
// received is refused at the input it arrived on, naming the sample (before:
// published, or blamed on the first node downstream that emitted it).
TEST(HostilePeer, ANonFiniteSampleReceivedIsRefusedWhereItEntered) {
  for (const double bad : {std::nan(""), HUGE_VAL, -HUGE_VAL}) {
    const ScratchDir dir("hostile_nonfinite");
    FakeSender sender;
    Child rx = start_receiver(dir, sender.endpoint(), "csv_sink");
    ASSERT_TRUE(sender.handshake()) << read_text(rx.log);
    sender.data(0, 0, 100, batch_envelope(0, 100));
    driftflow::msg::Envelope e;
    e.ParseFromString(batch_envelope(100, 100));
    e.mutable_batch()->set_values(7, bad);
    sender.data(1, 100, 100, e.SerializeAsString());
    EXPECT_EQ(wait_exit(rx), 1) << read_text(rx.log);
    const std::string log = read_text(rx.log);
    const std::string value = std::isnan(bad) ? "NaN" : bad > 0 ? "+inf" : "-inf";
    EXPECT_NE(log.find("failed: node 'sink': input 'in' (stream 'raw'): " + value +
                       " received at sample 107: a stream carries finite values only"),
              std::string::npos)
        << log;
    EXPECT_FALSE(std::filesystem::exists(dir / "out" / "r.csv")) << "nothing published";
  }
}

// Samples numbered wrongly by a sender: a header that does not say what its
// batch holds, and samples sent twice, stop the graph naming the message;
// a hole the sender did not mark as a gap is counted and said as one.
// Before, each was written as it came, with "0 gaps (0 samples lost)".
TEST(HostilePeer, SamplesNumberedWronglyAreRefusedOrCountedAsAGap) {
  // Ten good samples, then message 1 with `header_first` in its header and
  // `batch` as its payload: refused with `said`.
  auto refused = [](const char* name, std::uint64_t header_first, const std::string& batch,
                    const std::string& said) {
    const ScratchDir dir(name);
    FakeSender sender;
    Child rx = start_receiver(dir, sender.endpoint(), "csv_sink");
    ASSERT_TRUE(sender.handshake()) << read_text(rx.log);
    sender.data(0, 0, 10, batch_envelope(0, 10));
    sender.data(1, header_first, 10, batch);
    EXPECT_EQ(wait_exit(rx), 1) << read_text(rx.log);
    EXPECT_NE(read_text(rx.log).find(said), std::string::npos) << read_text(rx.log);
  };
  refused("hostile_header_lies", 10, batch_envelope(10, 3),
          "data message 1 of producer 'hostile-peer' says samples [10, 20) in its header, but its "
          "batch holds [10, 13)");
  refused("hostile_overlap", 5, batch_envelope(5, 10),
          "sequence 1 of producer 'hostile-peer' starts at sample 5, but sample 10 comes next: "
          "samples 5..9 would be taken twice");
  const ScratchDir dir("hostile_jump");
  FakeSender sender;
  Child rx = start_receiver(dir, sender.endpoint(), "csv_sink");
  ASSERT_TRUE(sender.handshake()) << read_text(rx.log);
  sender.data(0, 0, 10, batch_envelope(0, 10));
  sender.data(1, 5000, 10, batch_envelope(5000, 10));
  sender.data(2, 5010, 0, end_envelope(20), true);
  ASSERT_EQ(wait_exit(rx), 0) << read_text(rx.log);
  const auto received = read_json(dir / "out" / "network.json")["network"][0];
  EXPECT_EQ(received["gaps"], 1) << received.dump(1);
  EXPECT_EQ(received["lost_samples"], 4990) << received.dump(1);
  EXPECT_NE(read_text(rx.log).find("starts at sample 5000, but sample 10 comes next, and the "
                                   "sender marked no gap"),
            std::string::npos)
      << read_text(rx.log);
}

TEST(HostilePeer, EnvelopeClaimingMoreBytesThanItHasIsRefusedWithoutAllocating) {
  const ScratchDir dir("hostile_length");
  FakeSender sender;
  Child rx = start_receiver(dir, sender.endpoint(), "null_sink");
  ASSERT_TRUE(sender.handshake()) << read_text(rx.log);
  // Envelope{sequence 0, batch: length 2^31 - 1} with 3 bytes of body.
  const std::string hostile("\x08\x00\x12\xff\xff\xff\xff\x07\x08\x01\x10", 11);
  sender.data(0, 0, 1, hostile);
  EXPECT_EQ(wait_exit(rx), 1) << read_text(rx.log);
  const std::string log = read_text(rx.log);
  EXPECT_NE(log.find("failed: node 'sink': input 'in' (stream 'raw'): undecodable message of 11 "
                     "bytes"),
            std::string::npos)
      << log;
}

TEST(HostilePeer, OversizedMessageIsDeliveredWhole) {
  // No size limit on a DATA message (docs/reliability.md): 2 million samples
  // (16 MB) in one message arrive complete.
  const ScratchDir dir("hostile_oversized");
  FakeSender sender;
  Child rx = start_receiver(dir, sender.endpoint(), "null_sink");
  ASSERT_TRUE(sender.handshake()) << read_text(rx.log);
  constexpr std::size_t kSamples = 2'000'000;
  sender.data(0, 0, kSamples, batch_envelope(0, kSamples));
  sender.data(1, kSamples, 0, end_envelope(kSamples), true);
  ASSERT_EQ(wait_exit(rx), 0) << read_text(rx.log);
  EXPECT_NE(read_text(rx.log).find("[sink] 2000000 samples"), std::string::npos)
      << read_text(rx.log);
}

}  // namespace
