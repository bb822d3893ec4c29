// The sending half of NetworkSender: what goes on the wire to each
// receiver, from its cursor, within its window, joining the envelopes that
// are already waiting into one message (docs/network.md, "Throughput").
#include <algorithm>
#include <cstring>

#include "net/envelope_frames.hpp"
#include "net/sender.hpp"

namespace driftflow::net {
namespace {

// Coalescing: at most this many envelopes and bytes in one wire message
// (chosen by measurement, docs/network.md).
constexpr std::size_t kCoalesceMessages = 64;
constexpr std::size_t kCoalesceBytes = std::size_t{256} << 10;

}  // namespace

// How many entries from `first` go into one wire message: consecutive
// ones already waiting (so a live stream's single message leaves at once),
// up to kCoalesceBytes, never the end of stream, and only to a receiver
// that reads such messages (1.2).
std::size_t NetworkSender::coalescable(const Session& s, std::size_t first) const {
  if (s.minor < kCoalesceMinor) return 1;
  std::size_t count = 0;
  std::size_t bytes = 0;
  for (std::size_t i = first; i < buffer_.size() && count < kCoalesceMessages; ++i) {
    const Entry& e = buffer_[i];
    if (e.end || (count > 0 && bytes + e.bytes > kCoalesceBytes)) break;
    bytes += e.bytes;
    ++count;
  }
  return std::max<std::size_t>(count, 1);
}

bool NetworkSender::send_entries(Session& s, std::size_t first, std::size_t count) {
  const Entry& head = buffer_[first];
  std::uint64_t samples = 0;
  for (std::size_t i = first; i < first + count; ++i) samples += buffer_[i].samples;
  header_.set_sequence(head.sequence);
  header_.set_first_sample(head.first_sample);
  header_.set_samples(samples);
  header_.set_end(head.end);
  header_.set_messages(count > 1 ? static_cast<std::uint32_t>(count) : 0);
  const bool gap = head.sequence != s.expected;
  header_.set_gap(gap);
  header_.set_stream_first_sample(gap ? stream_first_sample_ : 0);
  zmq::message_t joined;
  zmq::message_t* payload = &buffer_[first].payload;
  if (count > 1) {
    // One copy into one frame: cheaper here than a system call and a
    // wake-up per message on both hosts (docs/network.md).
    joined = join_envelopes(first, count);
    payload = &joined;
  }
  std::size_t bytes = 0;
  const auto result = peer_->send(s.route, header_, payload, &bytes);
  if (result == PeerSocket::SendResult::kBusy) return false;
  if (result == PeerSocket::SendResult::kGone) {
    s.attached = false;
    log("receiver '" + s.id + "' is gone at sequence " + std::to_string(s.cursor) +
        "; its position is kept for when it returns");
    return false;
  }
  ++stats_.wire_messages;
  stats_.wire_bytes += bytes;
  for (std::size_t i = first; i < first + count; ++i) {
    if (buffer_[i].sequence < s.high_sent) ++stats_.retransmissions;
  }
  const std::uint64_t last = buffer_[first + count - 1].sequence;
  s.high_sent = std::max(s.high_sent, last + 1);
  s.expected = last + 1;
  s.cursor = last + 1;
  return true;
}

zmq::message_t NetworkSender::join_envelopes(std::size_t first, std::size_t count) {
  std::size_t size = 0;
  for (std::size_t i = first; i < first + count; ++i) {
    size += varint_size(buffer_[i].bytes) + buffer_[i].bytes;
  }
  zmq::message_t joined = buffers_->message(size);
  auto* at = static_cast<std::uint8_t*>(joined.data());
  for (std::size_t i = first; i < first + count; ++i) {
    at = write_varint(buffer_[i].bytes, at);
    std::memcpy(at, buffer_[i].payload.data(), buffer_[i].bytes);
    at += buffer_[i].bytes;
  }
  return joined;
}

std::uint64_t NetworkSender::in_flight(const Session& s) const {
  const std::uint64_t oldest = buffer_.empty() ? next_sequence_ : buffer_.front().sequence;
  const auto offset = [&](std::uint64_t sequence) {
    if (sequence >= next_sequence_) return stream_bytes_;
    return buffer_[static_cast<std::size_t>(std::max(sequence, oldest) - oldest)].offset;
  };
  return s.cursor > s.window_start ? offset(s.cursor) - offset(s.window_start) : 0;
}

void NetworkSender::pump() {
  if (buffer_.empty()) return;
  const std::uint64_t oldest = buffer_.front().sequence;
  for (auto& [id, s] : sessions_) {
    if (!s.attached) continue;
    if (s.cursor < oldest) s.cursor = oldest;  // evicted under the cursor: a gap
    // A window in bytes, not ZeroMQ's high-water mark in messages: what is
    // queued for the wire stays bounded whatever the message size, and
    // coalesced copies never pile up in ZeroMQ's queue.
    while (s.cursor < next_sequence_ && in_flight(s) < kSendWindowBytes) {
      const auto first = static_cast<std::size_t>(s.cursor - oldest);
      if (!send_entries(s, first, coalescable(s, first))) break;
    }
  }
}

}  // namespace driftflow::net
