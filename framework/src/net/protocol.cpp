#include "net/protocol.hpp"

#include <random>

namespace driftflow::net {

zmq::message_t header_frame(const wire::WireHeader& header) {
  zmq::message_t frame(header.ByteSizeLong());
  header.SerializeToArray(frame.data(), static_cast<int>(frame.size()));
  return frame;
}

bool parse_header(const zmq::message_t& frame, wire::WireHeader& header) {
  return header.ParseFromArray(frame.data(), static_cast<int>(frame.size()));
}

wire::WireHeader control(wire::WireHeader::Kind kind, const StreamConfig& config,
                         wire::WireHeader::Role role) {
  wire::WireHeader h;
  h.set_protocol_major(kProtocolMajor);
  h.set_protocol_minor(kProtocolMinor);
  h.set_kind(kind);
  h.set_role(role);
  h.set_stream(config.stream);
  h.set_producer_id(config.peer_id);
  return h;
}

void set_common_options(zmq::socket_t& socket, const StreamConfig& config) {
  socket.set(zmq::sockopt::linger, 200);
  socket.set(zmq::sockopt::heartbeat_ivl, config.heartbeat_ms);
  socket.set(zmq::sockopt::heartbeat_timeout, 3 * config.heartbeat_ms);
  socket.set(zmq::sockopt::heartbeat_ttl, 3 * config.heartbeat_ms);
  // A connecting side retries after 10 ms, doubling up to 1 s: a receiver
  // started before its sender is connected within ~10 ms of the bind (at
  // 100 ms it waited 50 ms on average), and a host that is away is not
  // called more than once a second.
  socket.set(zmq::sockopt::reconnect_ivl, 10);
  socket.set(zmq::sockopt::reconnect_ivl_max, 1000);
  socket.set(zmq::sockopt::sndhwm, 1000);
  socket.set(zmq::sockopt::rcvhwm, 1000);
  // A peer cannot make us allocate without bound: ZeroMQ drops the
  // connection of a peer that announces a bigger frame than this. 64 MiB is
  // thousands of times a normal batch.
  socket.set(zmq::sockopt::maxmsgsize, std::int64_t{64} << 20);
}

std::string peer_id_taken(const std::string& role, const std::string& peer_id,
                          const std::string& stream) {
  return "a " + role + " with peer_id '" + peer_id + "' is already connected to stream '" + stream +
         "' (two " + (role == "sender" ? "sending" : "receiving") +
         " graphs with one peer_id?); give each its own (network." + stream + ".peer_id)";
}

std::optional<std::string> peer_id_problem(const std::string& peer_id) {
  if (!peer_id.empty() && peer_id.front() != '#' &&
      peer_id.find_first_of("\t\r\n") == std::string::npos) {
    return std::nullopt;
  }
  std::string shown;
  for (const char c : peer_id)
    shown += c == '\t' ? "\\t" : c == '\n' ? "\\n" : c == '\r' ? "\\r" : std::string(1, c);
  return "peer id '" + shown +
         "' cannot be used: a peer id is not empty, has no tab or line break and does not "
         "start with '#' (a receiver's state file keeps one line per peer id)";
}

std::uint64_t new_instance_id() {
  std::random_device device;
  std::uint64_t id = 0;
  while (id == 0) id = (std::uint64_t{device()} << 32) ^ device();
  return id;
}

std::string version_problem(const wire::WireHeader& peer) {
  if (peer.protocol_major() == kProtocolMajor) return {};
  return "peer '" + peer.producer_id() + "' speaks driftflow network protocol " +
         std::to_string(peer.protocol_major()) + "." + std::to_string(peer.protocol_minor()) +
         ", this build speaks " + std::to_string(kProtocolMajor) + "." +
         std::to_string(kProtocolMinor) + " (major versions differ; upgrade one side)";
}

}  // namespace driftflow::net
