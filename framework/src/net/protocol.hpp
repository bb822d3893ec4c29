#pragma once
// The driftflow network protocol over ZeroMQ (docs/network.md): versions,
// the resolved configuration of one network stream, and the small helpers
// both ends share (header frames, socket options, statistics).
#include <cstdint>
#include <optional>
#include <string>
#include <zmq.hpp>

#include "driftflow/wire.pb.h"
#include "net/link_stats.hpp"
#include "net/stream_binding.hpp"

namespace driftflow::net {

// A peer with another major version is refused at connect time; minor
// versions only add fields, which protobuf lets older readers skip.
inline constexpr std::uint32_t kProtocolMajor = 1;
// 1.1: BYE; 1.2: float32 samples; 1.3: ACK.retain_from for checkpoints
inline constexpr std::uint32_t kProtocolMinor = 3;
// The first minor version that reads Batch.values_f32, and DATA messages
// of several envelopes (WireHeader.messages).
inline constexpr std::uint32_t kFloat32Minor = 2;
inline constexpr std::uint32_t kCoalesceMinor = 2;
// The first minor version that keeps what ACK.retain_from asks for.
inline constexpr std::uint32_t kRetainMinor = 3;

// Bytes a sender has sent to one receiver and not had acknowledged: at
// 1, 4 and 16 MiB the two-process chain moved 87-115, 84-90 and 65-82
// M samples/s (docs/network.md); smaller keeps less in memory and cache,
// and 2 MiB leaves a slower link some room.
// A receiver acknowledges after a quarter of it, so a sender never waits
// for the acknowledgement timer while data flows.
inline constexpr std::uint64_t kSendWindowBytes = std::uint64_t{2} << 20;
inline constexpr std::uint64_t kAckBytes = kSendWindowBytes / 4;

// replay_seconds is what a receiver may miss and still get back; the
// buffer also holds what is in flight, and a stream replayed faster than
// real time has more in flight than a few seconds of it (a 100 Hz file
// read at 10^8 samples/s: 60 s of stream is 6000 samples, one batch, and
// the sender waited for an acknowledgement after every message). So under
// `block` the seconds bound applies only above this many bytes (chosen by
// measurement, docs/network.md); replay_bytes still bounds everything. A
// checkpointing receiver asks for a checkpoint once half of it (or of a
// smaller replay_bytes) has arrived since the last one, so that a fast
// stream does not wait for the interval.
inline constexpr std::uint64_t kInFlightBytes = 8ull << 20;

// Frames. A header is one frame; DATA is followed by the Envelope frame.
zmq::message_t header_frame(const wire::WireHeader& header);
bool parse_header(const zmq::message_t& frame, wire::WireHeader& header);
wire::WireHeader control(wire::WireHeader::Kind kind, const StreamConfig& config,
                         wire::WireHeader::Role role);

// Socket options both ends use: heartbeats so a dead peer is noticed within
// a few intervals, fast reconnects, no linger beyond a short flush.
void set_common_options(zmq::socket_t& socket, const StreamConfig& config);

// The refusal of a second peer (`role`: "sender" / "receiver") whose
// peer_id is already connected to `stream` from another graph.
std::string peer_id_taken(const std::string& role, const std::string& peer_id,
                          const std::string& stream);

// Why a peer id cannot be used (a receiver saves positions by it, one line
// each, in its state file): empty, a tab or line break, or a leading '#'.
std::optional<std::string> peer_id_problem(const std::string& peer_id);

// A random, non-zero id for WireHeader::instance.
std::uint64_t new_instance_id();

// "this build speaks 1.0, peer 'x' speaks 2.3" or empty when compatible.
std::string version_problem(const wire::WireHeader& peer);

}  // namespace driftflow::net
