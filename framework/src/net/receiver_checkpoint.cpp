// The receiver's part in aligned checkpoints (docs/checkpoint.md). A
// stream that comes from the network has no source node: its receiver is
// the source, so it injects the run's markers into what it forwards, each
// with the position every producer's stream had reached at that point.
// The graph saves that position with the checkpoint; once the checkpoint
// is committed, the acknowledgements ask the sender to keep everything
// from there on (ACK.retain_from), so a receiver killed after it finds
// the rest in the sender's replay buffer. Just before the end it asks for
// one more checkpoint, and lets the sender go only once that one is
// committed: a kill while the graph computes its final results resumes
// without the sender.
#include <algorithm>

#include "driftflow/state_buffer.hpp"
#include "net/receiver.hpp"

namespace driftflow::net {

void NetworkReceiver::take_part_in_checkpoints(StreamCheckpoints& checkpoints,
                                               std::uint64_t first_id) {
  checkpoints_ = &checkpoints;
  marker_last_ = first_id;
  if (!config_.state_file.empty()) {
    // The checkpoint holds the position, consistent with the nodes' states;
    // a state file's would run ahead of them.
    log("state_file " + config_.state_file + " is not used: with --checkpoint the position " +
        "is saved in the checkpoint");
    producers_.clear();
    config_.state_file.clear();
  }
}

// Per producer: id, session, next sequence, next sample, and flags; then
// the stream's totals, so the end of stream counts every sample.
std::vector<std::byte> NetworkReceiver::position() const {
  StateBuffer out;
  std::uint64_t count = 0;
  for (const auto& [id, p] : producers_) count += p.has_position ? 1 : 0;
  out.value(count);
  for (const auto& [id, p] : producers_) {
    if (!p.has_position) continue;
    out.text(id);
    out.value(p.session);
    out.value(p.next_sequence);
    out.value(p.next_sample);
    out.flag(p.ended);
    out.flag(p.took_data);
    out.flag(p.session_broken);
  }
  out.value(stats_.messages);
  out.value(stats_.samples);
  // What was lost before the checkpoint stays in the run's account.
  out.value(stats_.gaps);
  out.value(stats_.lost_samples);
  out.value<std::uint64_t>(stats_.gap_ranges.size());
  for (const auto& gap : stats_.gap_ranges) {
    out.text(gap.producer);
    out.value(gap.first);
    out.value(gap.end);
  }
  out.value<std::uint64_t>(stats_.session_breaks.size());
  for (const auto& at : stats_.session_breaks) {
    out.text(at.producer);
    out.value(at.end);
  }
  return out.take();
}

void NetworkReceiver::restore_position(std::span<const std::byte> position) {
  StateBytesReader in(position);
  // Each producer takes at least its id's length and three numbers.
  const auto count = in.count(4 * sizeof(std::uint64_t), "producers");
  producers_.clear();
  ended_ = 0;
  for (std::uint64_t k = 0; k < count; ++k) {
    Producer p;
    p.id = in.text();
    p.session = in.value<std::uint64_t>();
    p.next_sequence = in.value<std::uint64_t>();
    p.next_sample = in.value<std::uint64_t>();
    p.ended = in.flag("a producer's ended flag");
    p.took_data = in.flag("a producer's took_data flag");
    p.session_broken = in.flag("a producer's session_broken flag");
    p.has_position = true;
    p.check_position = p.took_data && !p.ended;
    p.confirmed = p.session_broken;
    if (p.ended) ++ended_;
    retain_[p.id] = p.next_sequence;
    producers_[p.id] = p;
  }
  stats_.messages = in.value<std::uint64_t>();
  stats_.samples = in.value<std::uint64_t>();
  stats_.gaps = in.value<std::uint64_t>();
  stats_.lost_samples = in.value<std::uint64_t>();
  const auto ranges = in.count(3 * sizeof(std::uint64_t), "gap ranges");
  if (ranges > LinkStats::kMaxGapRanges) throw std::runtime_error("saved gap ranges: too many");
  for (std::uint64_t k = 0; k < ranges; ++k) {
    LinkStats::GapRange gap;
    gap.producer = in.text();
    gap.first = in.value<std::uint64_t>();
    gap.end = in.value<std::uint64_t>();
    stats_.gap_ranges.push_back(std::move(gap));
  }
  const auto breaks = in.count(2 * sizeof(std::uint64_t), "session breaks");
  for (std::uint64_t k = 0; k < breaks; ++k) {
    LinkStats::SessionBreak at;
    at.producer = in.text();
    at.end = in.value<std::uint64_t>();
    // The run is as partial as the one that saw the break.
    shared_.mark_partial("stream '" + config_.stream + "': producer '" + at.producer +
                         "' came back with a new session after sample " + std::to_string(at.end) +
                         " (before the checkpoint this run resumed)");
    stats_.session_breaks.push_back(std::move(at));
  }
  if (in.remaining() != 0) throw std::runtime_error("saved stream position has trailing bytes");
  end_restored_ = ended_ >= config_.producers;
  if (end_restored_) {
    log("resumed after the whole stream had arrived: ending it now (" +
        std::to_string(stats_.samples) + " samples)");
  }
}

// Once the whole stream is in, only the last marker (ready_to_end) goes:
// were markers still injected on the interval, a commit that takes longer
// than the interval would be followed by another marker every time, and
// the end would wait for ever.
void NetworkReceiver::step_checkpoints() {
  if (!retention_released_ && !end_forwarded_ && checkpoints_->closed()) {
    // No checkpoint will be committed again: a sender under block would
    // wait for ever for one. It may forget what this receiver holds.
    retention_released_ = true;
    log("a node has finished, so no more checkpoints are taken: the sender need not keep " +
        std::string("anything more, and a crash from now on resumes from the last checkpoint ") +
        "with a reported gap");
  }
  if (!end_forwarded_ && ended_ < config_.producers) {
    const std::uint64_t id = stats_.wire_bytes - marker_wire_bytes_ >= early_checkpoint_bytes()
                                 ? checkpoints_->due_now(marker_last_)
                                 : checkpoints_->due(marker_last_);
    if (id != 0) inject_marker(id);
  }
  note_commits();
}

// Half of what the most frugal sender keeps of a stream whatever its rate:
// a stream replayed faster than real time fills that long before the
// interval, and its sender would otherwise wait for every commit.
std::uint64_t NetworkReceiver::early_checkpoint_bytes() const {
  std::uint64_t kept = kInFlightBytes;
  for (const auto& [id, p] : producers_) {
    if (p.sender_replay_bytes != 0) kept = std::min(kept, p.sender_replay_bytes);
  }
  return kept / 2;
}

void NetworkReceiver::inject_marker(std::uint64_t id) {
  marker_last_ = id;
  marker_wire_bytes_ = stats_.wire_bytes;
  Marker marker{id, {}, stats_.wire_bytes};
  for (const auto& [name, p] : producers_) {
    if (p.has_position) marker.next_sequence[name] = p.next_sequence;
  }
  markers_.push_back(std::move(marker));
  const auto bytes = position();
  zmq::message_t id_frame(&id, sizeof id);
  zmq::message_t position_frame(bytes.data(), bytes.size());
  forward_frames(id_frame, position_frame);
}

void NetworkReceiver::forward_frames(zmq::message_t& first, zmq::message_t& second) {
  for (auto& consumer : consumers_) {
    zmq::message_t a, b;
    a.copy(first);
    b.copy(second);
    while (!consumer.send(a, zmq::send_flags::sndmore)) {
      if (shared_.abort) return;
    }
    while (!consumer.send(b, zmq::send_flags::none)) {
      if (shared_.abort) return;
    }
  }
}

// The committed checkpoint's positions become what the sender must keep.
void NetworkReceiver::note_commits() {
  const std::uint64_t committed = checkpoints_->committed();
  while (!markers_.empty() && markers_.front().id <= committed) {
    Marker& marker = markers_.front();
    if (markers_.size() == 1 || markers_[1].id > committed) {
      retain_ = std::move(marker.next_sequence);
      check_replay_room(marker.wire_bytes - committed_wire_bytes_);
      committed_wire_bytes_ = marker.wire_bytes;
    }
    markers_.pop_front();
  }
}

// A producer the committed checkpoint did not know yet is kept whole.
std::uint64_t NetworkReceiver::retain_for(const Producer& p) const {
  if (end_released_ || retention_released_) return p.next_sequence;
  const auto it = retain_.find(p.id);
  return it == retain_.end() ? 0 : it->second;
}

// What a checkpoint interval brought against what the senders keep. Under
// drop_oldest a crash would lose the difference (a gap at resume): said
// the first time. Under block the sender waits for each commit: said when
// it lasts (a resumed receiver catching up fills the buffer once anyway).
void NetworkReceiver::check_replay_room(std::uint64_t interval_bytes) {
  constexpr int kCrowdedCommits = 5;
  if (replay_room_warned_) return;
  bool crowded = false;
  for (const auto& [id, p] : producers_) {
    if (p.sender_replay_bytes == 0 || interval_bytes * 4 < p.sender_replay_bytes * 3) continue;
    crowded = true;
    if (!p.sender_drops_oldest && crowded_commits_ + 1 < kCrowdedCommits) continue;
    if (p.sender_drops_oldest && interval_bytes <= p.sender_replay_bytes) continue;
    const std::string between = std::to_string(interval_bytes >> 10) + " KiB arrived between " +
                                "two checkpoints, producer '" + id + "' keeps " +
                                std::to_string(p.sender_replay_bytes >> 10) + " KiB (replay_bytes)";
    log("warning: " + between +
        (p.sender_drops_oldest
             ? ", dropping the oldest: a resume after a crash may see a gap"
             : ": the sender waits for each checkpoint to be committed, so the stream is slowed") +
        "; checkpoint more often (--checkpoint-every) or give the sender more replay_bytes");
    replay_room_warned_ = true;
    return;
  }
  crowded_commits_ = crowded ? crowded_commits_ + 1 : 0;
}

// At the handshake: whether the sender keeps what a resume needs. An older
// one forgets what this receiver holds; one that drops the oldest after
// replay_seconds forgets, when the checkpoint interval is longer, what a
// resume from the last checkpoint would need (the early checkpoints of
// step_checkpoints() bound the bytes, not the time).
void NetworkReceiver::check_sender_keeps(const Producer& p, double replay_seconds) const {
  if (p.sender_minor < kRetainMinor) {
    log("warning: producer '" + p.id + "' speaks protocol 1." + std::to_string(p.sender_minor) +
        ": it forgets what this receiver holds, not what its checkpoint needs, so a resume " +
        "may see a gap (upgrade it to 1." + std::to_string(kRetainMinor) + ")");
    return;
  }
  const double interval_s = std::chrono::duration<double>(checkpoints_->interval()).count();
  if (p.sender_drops_oldest && replay_seconds > 0 && interval_s > replay_seconds) {
    log("warning: producer '" + p.id + "' drops the oldest of its stream after " +
        std::to_string(replay_seconds) + " s (replay_seconds), less than the " +
        std::to_string(interval_s) + " s between checkpoints: a resume after a crash may " +
        "see a gap; checkpoint more often (--checkpoint-every) or give the sender a longer " +
        "replay_seconds");
  }
}

// Before the end goes to the graph: the marker of one last checkpoint,
// taken as soon as none is in flight, unless a node has finished (then
// none can be committed) or the run resumed after the end had arrived.
bool NetworkReceiver::ready_to_end() {
  if (checkpoints_ == nullptr || end_restored_ || final_marker_ != 0) return true;
  note_commits();
  if (const std::uint64_t id = checkpoints_->due_now(marker_last_); id != 0) {
    inject_marker(id);
    final_marker_ = id;
    return true;
  }
  if (checkpoints_->closed()) {
    log("the end of the stream is covered by no checkpoint (a node had already finished): a " +
        std::string("crash before the results are published cannot be resumed"));
    final_marker_ = kNoFinalMarker;
    return true;
  }
  return false;  // the checkpoint in flight is committed first
}

// After the end went to the graph: the sender is let go once the last
// checkpoint is committed (or none can be).
bool NetworkReceiver::end_released() {
  if (end_released_) return true;
  if (checkpoints_ != nullptr && !end_restored_ && final_marker_ != kNoFinalMarker) {
    note_commits();
    if (checkpoints_->committed() < final_marker_) {
      if (!checkpoints_->closed()) return false;
      log("the checkpoint before the end of the stream was not committed; letting the sender go");
    }
  }
  end_released_ = true;
  return true;
}

}  // namespace driftflow::net
