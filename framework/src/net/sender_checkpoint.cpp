// The sender's part in aligned checkpoints (docs/checkpoint.md). The
// producing node passes each marker into the inproc link after the
// messages that belong to the checkpoint; this end saves its session and
// position there, and hands them over only once no receiver will need a
// message before the marker again: it holds them, or, when it takes
// checkpoints too, its committed checkpoint covers them (the same
// acknowledgement that lets the replay buffer forget them). The sender is
// a sink whose output is flushed when the receivers have it for good. A
// sending graph resumed from that checkpoint goes on with the same session
// from the same sequence, so a receiver that had more skips the repeated
// messages, and the stream has each message once, even when both ends
// were killed.
#include <algorithm>
#include <cstring>

#include "driftflow/state_buffer.hpp"
#include "net/sender.hpp"

namespace driftflow::net {

void NetworkSender::take_part_in_checkpoints(StreamCheckpoints& checkpoints,
                                             std::size_t participant) {
  checkpoints_ = &checkpoints;
  participant_ = participant;
}

std::vector<std::byte> NetworkSender::position() const {
  StateBuffer out;
  out.value(session_);
  out.value(next_sequence_);
  out.value(next_sample_);
  out.value(stream_first_sample_);
  out.flag(have_first_sample_);
  out.value(stream_bytes_);
  out.value(stats_.messages);
  out.value(stats_.samples);
  return out.take();
}

void NetworkSender::restore_position(std::span<const std::byte> position) {
  StateBytesReader in(position);
  session_ = in.value<std::uint64_t>();
  next_sequence_ = in.value<std::uint64_t>();
  next_sample_ = in.value<std::uint64_t>();
  stream_first_sample_ = in.value<std::uint64_t>();
  have_first_sample_ = in.flag("the first-sample flag");
  stream_bytes_ = in.value<std::uint64_t>();
  stats_.messages = in.value<std::uint64_t>();
  stats_.samples = in.value<std::uint64_t>();
  if (in.remaining() != 0) throw std::runtime_error("saved stream position has trailing bytes");
  if (session_ == 0) throw std::runtime_error("saved stream position has no session");
  header_.set_session(session_);
  log("resuming session " + std::to_string(session_) + " from the checkpoint: sequence " +
      std::to_string(next_sequence_) + ", sample " + std::to_string(next_sample_));
}

void NetworkSender::take_marker(const zmq::message_t& id_frame) {
  zmq::message_t rest;
  if (!pull_.recv(rest, zmq::recv_flags::none) || id_frame.size() != sizeof(std::uint64_t)) {
    throw std::logic_error("malformed checkpoint marker from the producing node");
  }
  std::uint64_t id = 0;
  std::memcpy(&id, id_frame.data(), sizeof id);
  if (checkpoints_ != nullptr) markers_.push_back({id, next_sequence_, position()});
}

// A marker is covered once as many receivers as the stream has (or
// expects) acknowledged everything before it for good. Under drop_oldest
// nothing waits for a receiver, this included: a resume may then leave a
// gap, reported.
void NetworkSender::deliver_covered_markers() {
  const bool wait = config_.backpressure == Backpressure::kBlock;
  while (!markers_.empty()) {
    const Marker& marker = markers_.front();
    std::uint32_t holding = 0;
    for (const auto& [id, s] : sessions_) {
      if (s.counted && s.acked >= marker.sequence) ++holding;
    }
    if (wait && marker.sequence > 0 && holding < config_.receivers) return;
    checkpoints_->deliver(participant_, marker.id, std::move(markers_.front().position));
    markers_.pop_front();
  }
}

}  // namespace driftflow::net
