#pragma once
// The driftflow network protocol over ZeroMQ (docs/network.md): versions,
// the resolved configuration of one network stream, and the small helpers
// both ends share (header frames, socket options, statistics).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>
#include <zmq.hpp>

#include "driftflow/graph.pb.h"
#include "driftflow/wire.pb.h"

namespace driftflow::net {

// A peer with another major version is refused at connect time; minor
// versions only add fields, which protobuf lets older readers skip.
inline constexpr std::uint32_t kProtocolMajor = 1;
inline constexpr std::uint32_t kProtocolMinor = 1;  // 1.1: BYE

enum class Backpressure { kBlock, kDropOldest };

// A StreamBinding with defaults applied and ${VAR} references expanded.
struct StreamConfig {
  std::string stream;
  std::string endpoint;
  bool bind = false;  // otherwise connect
  Backpressure backpressure = Backpressure::kBlock;
  double replay_seconds = 60;
  std::uint64_t replay_bytes = 64ull << 20;
  std::uint32_t receivers = 1;
  std::uint32_t producers = 1;
  std::string state_file;
  std::string peer_id;
  std::string clock_domain = "steady";
  int heartbeat_ms = 1000;
  int drain_timeout_ms = 5000;
  std::string secret_key_file;
  std::vector<std::string> trusted_key_files;
  bool insecure = false;
  bool secure() const { return !secret_key_file.empty(); }
};

// `is_output`: the stream has a producer in this graph (we send). Throws
// std::runtime_error naming the stream and the field on a bad binding.
StreamConfig resolve_binding(const graph::StreamBinding& binding, bool is_output,
                             const std::string& graph_name);

// "${NAME}" and "${NAME:-default}" from the environment, so one graph file
// serves many hosts; an unset variable without default is an error.
std::string expand_environment(const std::string& text, const std::string& what);

// Per stream and direction; reported at the end of a run.
struct LinkStats {
  std::uint64_t messages = 0;  // data messages delivered (receiver) / accepted (sender)
  std::uint64_t samples = 0;
  std::uint64_t wire_messages = 0;  // data messages put on / taken off the wire
  std::uint64_t wire_bytes = 0;
  std::uint64_t retransmissions = 0;  // sender: data messages sent again after a resume
  std::uint64_t duplicates = 0;       // receiver: data messages already held, dropped
  std::uint64_t gaps = 0;             // receiver: ranges lost (buffer overflow upstream)
  std::uint64_t lost_samples = 0;     // receiver: samples in those ranges
  // Sender, drop_oldest: messages evicted before every receiver acknowledged
  // them (some may have arrived: an upper bound of what receivers lose) and,
  // of their samples, those never sent to some receiver (a lower bound). A
  // receiver's gaps are the exact account.
  std::uint64_t dropped_messages = 0;
  std::uint64_t dropped_samples = 0;
  std::uint64_t dropped_unsent_samples = 0;
  std::uint64_t reconnects = 0;  // handshakes after the first
  // Receiver: the lost ranges [first, end) in sample indices, by producer,
  // the first kMaxGapRanges of them (gaps counts them all).
  struct GapRange {
    std::string producer;
    std::uint64_t first = 0;
    std::uint64_t end = 0;
  };
  static constexpr std::size_t kMaxGapRanges = 1000;
  std::vector<GapRange> gap_ranges;
};

std::string to_json(const std::string& stream, const std::string& direction,
                    const LinkStats& stats);
std::string summary(const LinkStats& stats);

// Frames. A header is one frame; DATA is followed by the Envelope frame.
zmq::message_t header_frame(const wire::WireHeader& header);
bool parse_header(const zmq::message_t& frame, wire::WireHeader& header);
wire::WireHeader control(wire::WireHeader::Kind kind, const StreamConfig& config,
                         wire::WireHeader::Role role);

// An Envelope with its sequence field (field 1, first in the buffer, as
// node_runner writes it) replaced: the receiver renumbers what it forwards
// so the inproc link stays gapless whatever happened on the wire.
zmq::message_t renumber_envelope(const zmq::message_t& envelope, std::uint64_t sequence);

// Socket options both ends use: heartbeats so a dead peer is noticed within
// a few intervals, fast reconnects, no linger beyond a short flush.
void set_common_options(zmq::socket_t& socket, const StreamConfig& config);

// "this build speaks 1.0, peer 'x' speaks 2.3" or empty when compatible.
std::string version_problem(const wire::WireHeader& peer);

}  // namespace driftflow::net
