#pragma once
// The one ZeroMQ socket of a network stream end. The bound side is a
// ROUTER (it serves several peers: fan-out for a sender, fan-in for a
// receiver and addresses each by routing id); the connecting side is a
// DEALER with a single peer. A socket monitor tells the connecting side
// when a handshake (re)succeeds, so it can say HELLO again after the peer
// restarted, and lets the bound side log peers refused at handshake.
#include <functional>
#include <string>
#include <vector>
#include <zmq.hpp>

#include "net/protocol.hpp"
#include "net/repeat_limiter.hpp"
#include "net/security.hpp"

namespace driftflow::net {

class PeerSocket {
 public:
  enum class Role { kSender, kReceiver };  // of the stream's data
  PeerSocket(zmq::context_t& context, const StreamConfig& config, Role role, ZapHandler* zap,
             std::function<void(const std::string&)> log);
  ~PeerSocket();

  const std::string& endpoint() const { return endpoint_; }  // wildcard resolved
  bool bound() const { return config_.bind; }

  struct Incoming {
    std::string route;  // routing id of the peer (bound side); empty otherwise
    wire::WireHeader header;
    zmq::message_t payload;
    bool has_payload = false;
    std::size_t bytes = 0;
  };
  // Non-blocking; false when nothing is waiting. Undecodable messages are
  // dropped (and counted in `malformed`).
  bool receive(Incoming& in);

  enum class SendResult { kSent, kBusy, kGone };
  SendResult send(const std::string& route, const wire::WireHeader& header, zmq::message_t* payload,
                  std::size_t* bytes = nullptr);

  enum class Event { kHandshake, kDisconnected };
  // Drains the monitor; handshake failures are logged here.
  std::vector<Event> events();

  // For zmq::poll: the data socket and the monitor.
  void add_poll_items(std::vector<zmq::pollitem_t>& items, bool want_input);

  std::uint64_t malformed = 0;

 private:
  const StreamConfig& config_;
  std::function<void(const std::string&)> log_;
  RepeatLimiter repeated_;  // handshake failures of a peer that keeps retrying
  zmq::socket_t socket_;
  zmq::socket_t monitor_;
  std::string endpoint_;
};

}  // namespace driftflow::net
