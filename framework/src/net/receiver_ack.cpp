// The receiver's acknowledgements (docs/network.md): when they are due,
// what they say (with checkpoints, also what the sender must keep:
// receiver_checkpoint.cpp), how long the loop may wait for the next one,
// and when the link may close after the end.
#include <algorithm>

#include "net/receiver.hpp"

namespace driftflow::net {
namespace {

// Acknowledgements go out every kAckEvery messages or kAckBytes under load
// and at most kAckInterval after the last unacknowledged message otherwise: a sender
// under `block` whose replay buffer is full waits no longer than that, and
// a live stream's replay buffer holds only what is in flight.
constexpr std::uint32_t kAckEvery = 32;  // messages
constexpr auto kAckInterval = std::chrono::milliseconds(1);
constexpr auto kIdlePoll = std::chrono::milliseconds(20);
constexpr auto kFinalAckRetry = std::chrono::milliseconds(200);

}  // namespace

bool NetworkReceiver::acknowledgement_due(const Producer& p,
                                          std::chrono::steady_clock::time_point now,
                                          bool force) const {
  if (!p.attached) return false;
  if (checkpoints_ != nullptr && (!p.retain_said || p.retain_sent != retain_for(p))) return true;
  if (p.unacked > 0) {
    return force || p.unacked >= kAckEvery || p.unacked_bytes >= kAckBytes ||
           now - p.last_ack >= kAckInterval;
  }
  // After the end: say it again until the sender confirms it heard it.
  return closing_deadline_ && p.ended && !p.confirmed && now - p.last_ack >= kFinalAckRetry;
}

// With checkpoints, the acknowledgement also says what the committed
// checkpoint needs kept (retain_from). The state file is written before the acknowledgement leaves,
// so the sender never forgets what the saved position still needs.
void NetworkReceiver::acknowledge(bool force) {
  const auto now = std::chrono::steady_clock::now();
  bool due = false;
  for (auto& [id, p] : producers_) due = due || acknowledgement_due(p, now, force);
  if (!due) return;
  save_state();
  for (auto& [id, p] : producers_) {
    if (!p.attached || (p.unacked == 0 && !acknowledgement_due(p, now, force))) continue;
    auto ack = control(wire::WireHeader::ACK, config_, wire::WireHeader::RECEIVER);
    ack.set_session(p.session);
    ack.set_next_sequence(p.next_sequence);
    if (checkpoints_ != nullptr) {
      p.retain_sent = retain_for(p);
      p.retain_said = true;
      ack.set_has_retain(true);
      ack.set_retain_from(p.retain_sent);
    }
    if (peer_->send(p.route, ack, nullptr) == PeerSocket::SendResult::kGone) p.attached = false;
    p.unacked = 0;
    p.unacked_bytes = 0;
    p.last_ack = now;
  }
}

// Short while an acknowledgement is pending, so it leaves on time.
std::chrono::milliseconds NetworkReceiver::poll_timeout(
    std::chrono::steady_clock::time_point now) const {
  auto timeout = kIdlePoll;
  for (const auto& [id, p] : producers_) {
    if (!p.attached) continue;
    if (p.unacked > 0) {
      timeout = std::min(timeout, kAckInterval);
    } else if (closing_deadline_ && p.ended && !p.confirmed) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(p.last_ack + kFinalAckRetry - now);
      timeout = std::min(timeout, std::max(left, std::chrono::milliseconds(0)));
    }
  }
  return timeout;
}

// Every producer ended: true once each confirmed, or the drain timeout passed.
bool NetworkReceiver::closed(std::chrono::steady_clock::time_point now) {
  std::uint32_t unconfirmed = 0;
  for (const auto& [id, p] : producers_) {
    if (p.ended && !p.confirmed) ++unconfirmed;
  }
  if (unconfirmed == 0) return true;
  if (now < *closing_deadline_) return false;
  if (end_restored_) {
    log("the sender did not come back within " + std::to_string(config_.drain_timeout_ms) +
        " ms to hear that the checkpoint covers its whole stream (it was let go when that " +
        "checkpoint was committed, unless the kill came first)");
    return true;
  }
  log("warning: " + std::to_string(unconfirmed) +
      " sender(s) did not confirm the acknowledgement of their end of stream within " +
      std::to_string(config_.drain_timeout_ms) +
      " ms (link down, or a sender older than protocol 1.1); every sample was received");
  return true;
}

}  // namespace driftflow::net
