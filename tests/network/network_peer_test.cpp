// A driftflow process against a hand-made ZeroMQ peer written here from
// the protocol description (docs/network.md), or against none: version
// refusal at connect time, CURVE keeping strangers out, and a sender's
// wait for its receivers' acknowledgement.
#include <gtest/gtest.h>

#include <csignal>
#include <memory>
#include <thread>
#include <zmq.hpp>

#include "driftflow/wire.pb.h"
#include "link_helpers.hpp"
#include "net/protocol.hpp"
#include "net/security.hpp"

namespace {

using namespace nettest;
using driftflow::wire::WireHeader;

// 2000 samples paced at 1 kHz in batches of 100: two seconds to talk to it.
Child slow_capture(const std::filesystem::path& dir, const std::string& binding) {
  return start_capture(dir, 2000,
                       "  param { key: \"sample_rate_hz\" value: \"1000\" }\n"
                       "  param { key: \"batch_size\" value: \"100\" }\n",
                       binding);
}

zmq::message_t frame(const WireHeader& h) {
  std::string bytes = h.SerializeAsString();
  return zmq::message_t(bytes.data(), bytes.size());
}

WireHeader hello(std::uint32_t major) {
  WireHeader h;
  h.set_protocol_major(major);
  h.set_protocol_minor(7);
  h.set_kind(WireHeader::HELLO);
  h.set_role(WireHeader::RECEIVER);
  h.set_stream("raw");
  h.set_producer_id("test-peer");
  return h;
}

// Waits up to `ms` for one message; the header of its first frame.
std::optional<WireHeader> receive(zmq::socket_t& socket, int ms) {
  zmq::pollitem_t item{socket.handle(), 0, ZMQ_POLLIN, 0};
  zmq::poll(&item, 1, std::chrono::milliseconds(ms));
  if ((item.revents & ZMQ_POLLIN) == 0) return std::nullopt;
  zmq::message_t first;
  (void)socket.recv(first);
  WireHeader h;
  h.ParseFromArray(first.data(), static_cast<int>(first.size()));
  while (first.more()) (void)socket.recv(first);
  return h;
}

TEST(NetworkPeer, SenderRefusesAReceiverWithAnotherMajorVersion) {
  const ScratchDir dir("version_sender");
  Child sender = slow_capture(dir, "insecure: true");
  const std::string endpoint = bound_endpoint(sender);
  ASSERT_FALSE(endpoint.empty()) << read_text(sender.log);
  zmq::context_t context;
  zmq::socket_t dealer(context, zmq::socket_type::dealer);
  dealer.set(zmq::sockopt::linger, 0);
  dealer.connect(endpoint);
  dealer.send(frame(hello(99)), zmq::send_flags::none);
  const auto reply = receive(dealer, 10000);
  ASSERT_TRUE(reply.has_value());
  EXPECT_EQ(reply->kind(), WireHeader::REFUSE);
  EXPECT_NE(reply->reason().find("protocol 99.7, this build speaks 1.3"), std::string::npos)
      << reply->reason();
  EXPECT_FALSE(wait_for(sender.log, "refused 'test-peer'", &sender).empty());
  kill_hard(sender);
}

TEST(NetworkPeer, ReceiverFailsClearlyOnASenderWithAnotherMajorVersion) {
  const ScratchDir dir("version_receiver");
  zmq::context_t context;
  zmq::socket_t router(context, zmq::socket_type::router);
  router.set(zmq::sockopt::linger, 0);
  router.bind("tcp://127.0.0.1:*");
  const std::string endpoint = router.get(zmq::sockopt::last_endpoint);
  write_text(dir / "process.pbtxt",
             "name: \"process\"\n"
             "node { name: \"sink\" plugin: \"null_sink\" input_stream: \"raw\" }\n"
             "network { stream: \"raw\" endpoint: \"" +
                 endpoint + "\" insecure: true }\n");
  Child receiver = run_graph(dir / "process.pbtxt", dir / "out", dir / "process.log");
  zmq::pollitem_t item{router.handle(), 0, ZMQ_POLLIN, 0};
  zmq::poll(&item, 1, std::chrono::seconds(10));
  ASSERT_TRUE(item.revents & ZMQ_POLLIN) << read_text(receiver.log);
  zmq::message_t id;
  zmq::message_t body;
  (void)router.recv(id);
  (void)router.recv(body);
  WireHeader h;
  ASSERT_TRUE(h.ParseFromArray(body.data(), static_cast<int>(body.size())));
  EXPECT_EQ(h.kind(), WireHeader::HELLO);
  EXPECT_EQ(h.protocol_major(), driftflow::net::kProtocolMajor);
  WireHeader welcome = hello(2);
  welcome.set_kind(WireHeader::WELCOME);
  welcome.set_role(WireHeader::SENDER);
  router.send(id, zmq::send_flags::sndmore);
  router.send(frame(welcome), zmq::send_flags::none);
  EXPECT_EQ(wait_exit(receiver), 1);
  EXPECT_NE(read_text(receiver.log)
                .find("speaks driftflow network protocol 2.7, this build speaks "
                      "1.3 (major versions differ"),
            std::string::npos)
      << read_text(receiver.log);
}

// A sending graph stopped (SIGTERM) while no receiver holds its stream has
// not delivered it: its run is published as partial, saying so (before:
// "complete", the undelivered samples only counted in the log).
TEST(NetworkPeer, ASenderStoppedBeforeAnyReceiverAcknowledgedPublishesItsRunAsPartial) {
  const ScratchDir dir("unacknowledged");
  Child sender = start_capture(dir, 300, "  param { key: \"batch_size\" value: \"100\" }\n",
                               "insecure: true drain_timeout_ms: 200");
  ASSERT_FALSE(bound_endpoint(sender).empty()) << read_text(sender.log);
  ASSERT_TRUE(running(sender)) << "a sender waits for its receiver\n" << read_text(sender.log);
  ::kill(sender.pid, SIGTERM);
  EXPECT_EQ(wait_exit(sender), 128 + SIGTERM) << read_text(sender.log);
  const auto run = read_json(dir / "cap_out" / "run.json");
  EXPECT_EQ(run["status"], "partial") << run.dump(1);
  // Beside the source's own line when the signal came before its end.
  const std::string said = "stream 'raw': stopped without the acknowledgement of 1 receiver(s); ";
  bool found = false;
  for (const auto& line : run["partial"]) {
    const std::string text = line.get<std::string>();
    found = found || (text.rfind(said, 0) == 0 &&
                      text.find("messages were not acknowledged") != std::string::npos);
  }
  EXPECT_TRUE(found) << run.dump(1);
}

// The end of stream, as a receiver written from docs/network.md sees it:
// its first acknowledgement of the end is "lost" (never sent), so the
// sender keeps waiting; the repeated one gets BYE, again for every repeat;
// once the receiver has gone the sender exits 0 without a stop signal.
TEST(NetworkPeer, SenderWaitsForTheFinalAcknowledgementAndSaysByeUntilTheReceiverLeaves) {
  const ScratchDir dir("bye");
  Child sender = slow_capture(dir, "insecure: true");
  const std::string endpoint = bound_endpoint(sender);
  ASSERT_FALSE(endpoint.empty()) << read_text(sender.log);
  zmq::context_t context;
  auto dealer = std::make_unique<zmq::socket_t>(context, zmq::socket_type::dealer);
  dealer->set(zmq::sockopt::linger, 0);
  dealer->connect(endpoint);
  dealer->send(frame(hello(driftflow::net::kProtocolMajor)), zmq::send_flags::none);
  const auto welcome = receive(*dealer, 10000);
  ASSERT_TRUE(welcome.has_value());
  ASSERT_EQ(welcome->kind(), WireHeader::WELCOME);
  WireHeader resume = hello(driftflow::net::kProtocolMajor);
  resume.set_kind(WireHeader::RESUME);
  resume.set_session(welcome->session());
  dealer->send(frame(resume), zmq::send_flags::none);
  // 2000 samples in batches of 100 and the end: sequences 0..20.
  std::uint64_t end_sequence = 0;
  while (true) {
    const auto data = receive(*dealer, 10000);
    ASSERT_TRUE(data.has_value()) << read_text(sender.log);
    if (data->kind() != WireHeader::DATA) continue;
    if (data->end()) {
      end_sequence = data->sequence();
      break;
    }
  }
  EXPECT_EQ(end_sequence, 20u);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_TRUE(running(sender)) << "the end is not acknowledged yet\n" << read_text(sender.log);
  WireHeader ack = hello(driftflow::net::kProtocolMajor);
  ack.set_kind(WireHeader::ACK);
  ack.set_session(welcome->session());
  ack.set_next_sequence(end_sequence + 1);
  for (int repeat = 0; repeat < 2; ++repeat) {
    dealer->send(frame(ack), zmq::send_flags::none);
    std::optional<WireHeader> reply;
    do {
      reply = receive(*dealer, 5000);
    } while (reply && reply->kind() != WireHeader::BYE);
    ASSERT_TRUE(reply.has_value()) << "no BYE after acknowledgement " << repeat << "\n"
                                   << read_text(sender.log);
  }
  dealer.reset();  // the receiver leaves
  EXPECT_EQ(wait_exit(sender, std::chrono::seconds(10)), 0) << read_text(sender.log);
  EXPECT_NE(read_text(sender.log).find("receiver 'test-peer' has the whole stream"),
            std::string::npos)
      << read_text(sender.log);
}

// Keys for a CURVE test: the capture host, the trusted processing host,
// and a stranger with a valid key pair nobody listed.
struct Keys {
  std::filesystem::path server, client, stranger;
};

Keys make_keys(const std::filesystem::path& dir) {
  driftflow::net::write_key_pair(dir / "server");
  driftflow::net::write_key_pair(dir / "client");
  driftflow::net::write_key_pair(dir / "stranger");
  return {dir / "server", dir / "client", dir / "stranger"};
}

// The binding fields of a CURVE endpoint: this side's key pair (OWN.key)
// and the one peer it trusts (TRUSTED.pub).
std::string curve_binding(const std::filesystem::path& own, const std::filesystem::path& trusted) {
  return "secret_key_file: \"" + own.string() + ".key\" trusted_key_file: \"" + trusted.string() +
         ".pub\"";
}

void curve_client(zmq::socket_t& socket, const Keys& keys, const std::filesystem::path& own) {
  const auto pair = driftflow::net::read_secret_key_file(own.string() + ".key");
  socket.set(zmq::sockopt::curve_serverkey,
             driftflow::net::read_public_key_file(keys.server.string() + ".pub"));
  socket.set(zmq::sockopt::curve_publickey, pair.public_key);
  socket.set(zmq::sockopt::curve_secretkey, pair.secret_key);
}

TEST(NetworkCurve, OnlyTheTrustedKeyGetsData) {
  const ScratchDir dir("curve");
  const Keys keys = make_keys(dir);
  Child sender = slow_capture(dir, curve_binding(keys.server, keys.client));
  const std::string endpoint = bound_endpoint(sender);
  ASSERT_FALSE(endpoint.empty()) << read_text(sender.log);
  zmq::context_t context;

  // A stranger with a well-formed key pair: ZAP refuses it, nothing comes back.
  zmq::socket_t stranger(context, zmq::socket_type::dealer);
  stranger.set(zmq::sockopt::linger, 0);
  curve_client(stranger, keys, keys.stranger);
  stranger.connect(endpoint);
  stranger.send(frame(hello(1)), zmq::send_flags::dontwait);
  EXPECT_FALSE(wait_for(sender.log, "its public key is not in trusted_key_file", &sender).empty())
      << read_text(sender.log);
  EXPECT_FALSE(receive(stranger, 300).has_value());

  // A plain (NULL mechanism) peer: refused at the ZMTP handshake.
  zmq::socket_t plain(context, zmq::socket_type::dealer);
  plain.set(zmq::sockopt::linger, 0);
  plain.connect(endpoint);
  plain.send(frame(hello(1)), zmq::send_flags::dontwait);
  EXPECT_FALSE(wait_for(sender.log, "handshake with a peer", &sender).empty())
      << read_text(sender.log);
  EXPECT_FALSE(receive(plain, 300).has_value());

  // The trusted processing graph gets the whole stream.
  write_text(dir / "process.pbtxt",
             process_graph_text(endpoint, curve_binding(keys.client, keys.server)));
  Child receiver = run_graph(dir / "process.pbtxt", dir / "run", dir / "process.log");
  ASSERT_EQ(wait_exit(receiver), 0) << read_text(receiver.log);
  ASSERT_EQ(wait_exit(sender), 0) << read_text(sender.log);
  const auto rows = read_sink_samples(dir / "run" / "out.csv");
  ASSERT_EQ(rows.size(), 2000u);
  EXPECT_EQ(rows.back().index, 1999u);
  EXPECT_EQ(rows.back().value, 1999 * 0.25);
  // Key material never reaches a log.
  const auto secret = driftflow::net::read_secret_key_file(keys.server.string() + ".key");
  EXPECT_EQ(read_text(sender.log).find(secret.secret_key), std::string::npos);
}

TEST(NetworkCurve, InsecureReceiverGetsNothingFromASecureSender) {
  const ScratchDir dir("curve_insecure");
  const Keys keys = make_keys(dir);
  Child sender = slow_capture(dir, curve_binding(keys.server, keys.client));
  const std::string endpoint = bound_endpoint(sender);
  ASSERT_FALSE(endpoint.empty()) << read_text(sender.log);
  write_text(dir / "process.pbtxt", process_graph_text(endpoint, "insecure: true"));
  Child receiver = run_graph(dir / "process.pbtxt", dir / "run", dir / "process.log");
  EXPECT_FALSE(wait_for(sender.log, "handshake with a peer", &sender).empty())
      << read_text(sender.log);
  EXPECT_TRUE(running(receiver));
  kill_hard(receiver);
  kill_hard(sender);
  EXPECT_EQ(read_text(receiver.log).find("producer"), std::string::npos) << read_text(receiver.log);
  EXPECT_FALSE(std::filesystem::exists(dir / "run" / "out.csv"));
}

}  // namespace
