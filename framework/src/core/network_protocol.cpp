#include "network_protocol.hpp"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace driftflow::net {
namespace {

std::string host_name() {
  char buffer[256] = {};
  if (gethostname(buffer, sizeof buffer - 1) != 0) return "host";
  return buffer;
}

}  // namespace

std::string expand_environment(const std::string& text, const std::string& what) {
  std::string out;
  std::size_t at = 0;
  while (true) {
    const auto open = text.find("${", at);
    if (open == std::string::npos) break;
    const auto close = text.find('}', open);
    if (close == std::string::npos) {
      throw std::runtime_error(what + ": unterminated ${ in '" + text + "'");
    }
    out += text.substr(at, open - at);
    std::string name = text.substr(open + 2, close - open - 2);
    std::optional<std::string> fallback;
    if (const auto dash = name.find(":-"); dash != std::string::npos) {
      fallback = name.substr(dash + 2);
      name = name.substr(0, dash);
    }
    const char* value = std::getenv(name.c_str());
    if (value != nullptr && *value != '\0') {
      out += value;
    } else if (fallback) {
      out += *fallback;
    } else {
      throw std::runtime_error(what + ": environment variable " + name + " is not set (write ${" +
                               name + ":-default} for a default)");
    }
    at = close + 1;
  }
  return out + text.substr(at);
}

StreamConfig resolve_binding(const graph::StreamBinding& binding, bool is_output,
                             const std::string& graph_name) {
  StreamConfig c;
  c.stream = binding.stream();
  const std::string where = "network stream '" + c.stream + "'";
  c.endpoint = expand_environment(binding.endpoint(), where + " endpoint");
  const bool tcp = c.endpoint.rfind("tcp://", 0) == 0;
  const bool ipc = c.endpoint.rfind("ipc://", 0) == 0;
  if (!tcp && !ipc) {
    throw std::runtime_error(where + ": endpoint '" + c.endpoint +
                             "' must start with tcp:// or ipc://");
  }
  switch (binding.mode()) {
    case graph::StreamBinding::BIND:
      c.bind = true;
      break;
    case graph::StreamBinding::CONNECT:
      c.bind = false;
      break;
    default:
      c.bind = is_output;
  }
  if (!c.bind && c.endpoint.find('*') != std::string::npos) {
    throw std::runtime_error(where + ": cannot connect to wildcard endpoint '" + c.endpoint + "'");
  }
  const std::string& bp = binding.backpressure();
  if (bp.empty() || bp == "block") {
    c.backpressure = Backpressure::kBlock;
  } else if (bp == "drop_oldest") {
    c.backpressure = Backpressure::kDropOldest;
  } else {
    throw std::runtime_error(where + ": backpressure '" + bp +
                             "' is not one of: block, drop_oldest");
  }
  if (binding.replay_seconds() < 0) {
    throw std::runtime_error(where + ": replay_seconds must be positive");
  }
  if (binding.replay_seconds() > 0) c.replay_seconds = binding.replay_seconds();
  if (binding.replay_bytes() > 0) c.replay_bytes = binding.replay_bytes();
  if (binding.receivers() > 0) c.receivers = binding.receivers();
  if (binding.producers() > 0) c.producers = binding.producers();
  if (binding.heartbeat_ms() > 0) c.heartbeat_ms = static_cast<int>(binding.heartbeat_ms());
  if (binding.drain_timeout_ms() > 0) {
    c.drain_timeout_ms = static_cast<int>(binding.drain_timeout_ms());
  }
  if (!binding.clock_domain().empty()) c.clock_domain = binding.clock_domain();
  c.state_file = expand_environment(binding.state_file(), where + " state_file");
  if (!c.state_file.empty() && is_output) {
    throw std::runtime_error(where + ": state_file is for input streams (the receiver's position)");
  }
  c.peer_id = expand_environment(binding.peer_id(), where + " peer_id");
  if (c.peer_id.empty()) {
    c.peer_id = host_name() + "/" + graph_name + (is_output ? "/" + c.stream : "");
  }
  c.secret_key_file = expand_environment(binding.secret_key_file(), where + " secret_key_file");
  for (const auto& file : binding.trusted_key_file()) {
    c.trusted_key_files.push_back(expand_environment(file, where + " trusted_key_file"));
  }
  c.insecure = binding.insecure();
  if (c.insecure && c.secure()) {
    throw std::runtime_error(where + ": says insecure: true and names a secret_key_file; pick one");
  }
  if (c.secure() && c.trusted_key_files.empty()) {
    throw std::runtime_error(where + ": secret_key_file needs trusted_key_file (" +
                             (c.bind ? "the public keys of the peers allowed in"
                                     : "the public key of the peer bound at the endpoint") +
                             ")");
  }
  if (!c.secure() && !c.trusted_key_files.empty()) {
    throw std::runtime_error(where + ": trusted_key_file needs secret_key_file (our key pair)");
  }
  if (!c.bind && c.secure() && c.trusted_key_files.size() != 1) {
    throw std::runtime_error(where +
                             ": a connecting stream trusts exactly one key (the server's), " +
                             std::to_string(c.trusted_key_files.size()) + " given");
  }
  if (tcp && !c.secure() && !c.insecure) {
    throw std::runtime_error(where + ": tcp endpoint without keys; give secret_key_file and " +
                             "trusted_key_file (see `driftflow keygen`), or insecure: true");
  }
  return c;
}

std::string to_json(const std::string& stream, const std::string& direction, const LinkStats& s) {
  nlohmann::ordered_json ranges = nlohmann::ordered_json::array();
  for (const auto& g : s.gap_ranges) {
    ranges.push_back({{"producer", g.producer}, {"first", g.first}, {"end", g.end}});
  }
  const nlohmann::ordered_json out = {{"stream", stream},
                                      {"direction", direction},
                                      {"messages", s.messages},
                                      {"samples", s.samples},
                                      {"wire_messages", s.wire_messages},
                                      {"wire_bytes", s.wire_bytes},
                                      {"retransmissions", s.retransmissions},
                                      {"duplicates_dropped", s.duplicates},
                                      {"gaps", s.gaps},
                                      {"lost_samples", s.lost_samples},
                                      {"gap_ranges", ranges},
                                      {"dropped_oldest_messages", s.dropped_messages},
                                      {"dropped_oldest_samples", s.dropped_samples},
                                      {"dropped_oldest_unsent_samples", s.dropped_unsent_samples},
                                      {"reconnects", s.reconnects}};
  return out.dump();
}

std::string summary(const LinkStats& s) {
  return std::to_string(s.messages) + " messages, " + std::to_string(s.samples) + " samples, " +
         std::to_string(s.wire_bytes) + " bytes on the wire, " + std::to_string(s.retransmissions) +
         " retransmitted, " + std::to_string(s.duplicates) + " duplicates dropped, " +
         std::to_string(s.gaps) + " gaps (" + std::to_string(s.lost_samples) + " samples lost), " +
         std::to_string(s.dropped_samples) + " samples dropped (drop_oldest), " +
         std::to_string(s.reconnects) + " reconnects";
}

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

zmq::message_t renumber_envelope(const zmq::message_t& envelope, std::uint64_t sequence) {
  namespace io = google::protobuf::io;
  const auto* data = static_cast<const std::uint8_t*>(envelope.data());
  const int size = static_cast<int>(envelope.size());
  io::CodedInputStream in(data, size);
  std::size_t skip = 0;
  // node_runner writes the sequence first (tag 0x08); proto3 would omit a
  // zero one when written by someone else, so accept its absence too.
  if (size > 0 && data[0] == 0x08) {
    in.Skip(1);
    std::uint64_t old = 0;
    if (!in.ReadVarint64(&old)) throw std::runtime_error("undecodable envelope sequence");
    skip = static_cast<std::size_t>(in.CurrentPosition());
  }
  const std::size_t head = 1 + io::CodedOutputStream::VarintSize64(sequence);
  zmq::message_t out(head + envelope.size() - skip);
  auto* target = static_cast<std::uint8_t*>(out.data());
  target[0] = 0x08;
  io::CodedOutputStream::WriteVarint64ToArray(sequence, target + 1);
  std::memcpy(target + head, data + skip, envelope.size() - skip);
  return out;
}

void set_common_options(zmq::socket_t& socket, const StreamConfig& config) {
  socket.set(zmq::sockopt::linger, 200);
  socket.set(zmq::sockopt::heartbeat_ivl, config.heartbeat_ms);
  socket.set(zmq::sockopt::heartbeat_timeout, 3 * config.heartbeat_ms);
  socket.set(zmq::sockopt::heartbeat_ttl, 3 * config.heartbeat_ms);
  socket.set(zmq::sockopt::reconnect_ivl, 100);
  socket.set(zmq::sockopt::reconnect_ivl_max, 1000);
  socket.set(zmq::sockopt::sndhwm, 1000);
  socket.set(zmq::sockopt::rcvhwm, 1000);
  // A peer cannot make us allocate without bound: ZeroMQ drops the
  // connection of a peer that announces a bigger frame than this. 64 MiB is
  // thousands of times a normal batch.
  socket.set(zmq::sockopt::maxmsgsize, std::int64_t{64} << 20);
}

std::string version_problem(const wire::WireHeader& peer) {
  if (peer.protocol_major() == kProtocolMajor) return {};
  return "peer '" + peer.producer_id() + "' speaks driftflow network protocol " +
         std::to_string(peer.protocol_major()) + "." + std::to_string(peer.protocol_minor()) +
         ", this build speaks " + std::to_string(kProtocolMajor) + "." +
         std::to_string(kProtocolMinor) + " (major versions differ; upgrade one side)";
}

}  // namespace driftflow::net
