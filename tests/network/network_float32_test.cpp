// Network streams sent as float32 (binding `sample_format: FLOAT32`,
// protocol 1.2): the receiver gets exactly the samples sent in half the
// bytes; a value float32 cannot hold stops the sender naming the node and
// the sample; a receiver of protocol 1.1, which would read float32 batches
// as empty, is refused with the reason; the field belongs to the sender.
#include <gtest/gtest.h>

#include <zmq.hpp>

#include "driftflow/wire.pb.h"
#include "link_helpers.hpp"

namespace {

using namespace nettest;
using driftflow::wire::WireHeader;

TEST(NetworkFloat32, ReceiverGetsEverySampleExactlyInHalfTheBytes) {
  constexpr std::size_t kSamples = 100000;
  std::uint64_t wire_bytes[2] = {0, 0};
  for (int float32 = 0; float32 < 2; ++float32) {
    const ScratchDir dir(float32 ? "f32_stream" : "f64_stream");
    ASSERT_TRUE(
        stream_to_end(dir, kSamples, "  param { key: \"batch_size\" value: \"1000\" }\n",
                      std::string("insecure: true") + (float32 ? " sample_format: FLOAT32" : "")));
    // The ramp i * 0.25 is exact in float32: the same values arrive.
    expect_ramp(read_sink_samples(dir / "run" / "out.csv"), 0, kSamples);
    wire_bytes[float32] = json_field(read_text(dir / "cap_out" / "network.json"), "wire_bytes");
  }
  ASSERT_GT(wire_bytes[0], 8 * kSamples);
  // 4 bytes a sample instead of 8, plus the same headers.
  EXPECT_LT(wire_bytes[1], wire_bytes[0] / 2 + wire_bytes[0] / 20)
      << wire_bytes[1] << " of " << wire_bytes[0];
}

TEST(NetworkFloat32, ValueFloat32CannotHoldStopsTheSenderNamingNodeAndSample) {
  const ScratchDir dir("f32_inexact");
  write_text(dir / "in.csv", "value\n0.5\n0.1\n0.25\n");
  write_text(dir / "capture.pbtxt", capture_graph_text(dir / "in.csv", "", "tcp://127.0.0.1:*",
                                                       "insecure: true sample_format: FLOAT32"));
  const auto result =
      run_cli({"run", (dir / "capture.pbtxt").string(), "--out", (dir / "cap_out").string()});
  EXPECT_EQ(result.exit_code, 1) << result.out;
  EXPECT_NE(result.out.find("node 'source'"), std::string::npos) << result.out;
  EXPECT_NE(result.out.find("stream 'raw' is sent as float32 (network sample_format: FLOAT32), "
                            "but sample 1 is 0.10000000000000001, which float32 cannot hold "
                            "exactly"),
            std::string::npos)
      << result.out;
}

TEST(NetworkFloat32, SampleFormatOnAReceivingBindingIsRefusedAtValidation) {
  const ScratchDir dir("f32_receiver");
  write_text(dir / "process.pbtxt",
             process_graph_text("tcp://127.0.0.1:5999", "insecure: true sample_format: FLOAT32"));
  const auto result = run_cli({"validate", (dir / "process.pbtxt").string()});
  EXPECT_NE(result.exit_code, 0) << result.out;
  EXPECT_NE(result.out.find("sample_format is chosen by the sending graph"), std::string::npos)
      << result.out;
}

// A hand-made receiver says HELLO as protocol 1.1 would.
std::optional<WireHeader> reply_to_hello_11(const std::string& endpoint) {
  zmq::context_t context;
  zmq::socket_t dealer(context, zmq::socket_type::dealer);
  dealer.set(zmq::sockopt::linger, 0);
  dealer.connect(endpoint);
  WireHeader h;
  h.set_protocol_major(1);
  h.set_protocol_minor(1);
  h.set_kind(WireHeader::HELLO);
  h.set_role(WireHeader::RECEIVER);
  h.set_stream("raw");
  h.set_producer_id("old-peer");
  const std::string bytes = h.SerializeAsString();
  dealer.send(zmq::message_t(bytes.data(), bytes.size()), zmq::send_flags::none);
  zmq::pollitem_t item{dealer.handle(), 0, ZMQ_POLLIN, 0};
  zmq::poll(&item, 1, std::chrono::seconds(10));
  if ((item.revents & ZMQ_POLLIN) == 0) return std::nullopt;
  zmq::message_t first;
  (void)dealer.recv(first);
  WireHeader reply;
  reply.ParseFromArray(first.data(), static_cast<int>(first.size()));
  return reply;
}

TEST(NetworkFloat32, ReceiverOfProtocol11IsRefusedAFloat32StreamAndServedAFloat64One) {
  for (const bool float32 : {true, false}) {
    const ScratchDir dir(float32 ? "f32_old_peer" : "f64_old_peer");
    Child sender =
        start_capture(dir, 2000,
                      "  param { key: \"sample_rate_hz\" value: \"1000\" }\n"
                      "  param { key: \"batch_size\" value: \"100\" }\n"
                      "  param { key: \"realtime\" value: \"true\" }\n",
                      std::string("insecure: true") + (float32 ? " sample_format: FLOAT32" : ""));
    const std::string endpoint = bound_endpoint(sender);
    ASSERT_FALSE(endpoint.empty()) << read_text(sender.log);
    const auto reply = reply_to_hello_11(endpoint);
    ASSERT_TRUE(reply.has_value()) << read_text(sender.log);
    if (float32) {
      EXPECT_EQ(reply->kind(), WireHeader::REFUSE);
      EXPECT_NE(reply->reason().find("stream 'raw' is sent as float32 (protocol 1.2); the "
                                     "receiver speaks 1.1: upgrade it, or send the stream as "
                                     "FLOAT64"),
                std::string::npos)
          << reply->reason();
    } else {
      EXPECT_EQ(reply->kind(), WireHeader::WELCOME);
    }
    kill_hard(sender);
  }
}

}  // namespace
