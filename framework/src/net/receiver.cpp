#include "net/receiver.hpp"

#include <atomic>
#include <memory>

#include "driftflow/messages.pb.h"
#include "driftflow/run_thread.hpp"
#include "net/envelope_frames.hpp"
#include "runtime/envelope_codec.hpp"
#include "runtime/tsan_handoff.hpp"

namespace driftflow::net {
namespace {

constexpr auto kResumeRetry = std::chrono::milliseconds(200);

}  // namespace

NetworkReceiver::NetworkReceiver(zmq::context_t& context, StreamConfig config, RunShared& shared,
                                 ZapHandler* zap)
    : context_(context), config_(std::move(config)), shared_(shared) {
  peer_ = std::make_unique<PeerSocket>(context, config_, PeerSocket::Role::kReceiver, zap,
                                       [this](const std::string& line) { log(line); });
  if (!config_.secure()) {
    log("warning: insecure: anyone who reaches " + peer_->endpoint() + " can feed this stream");
  }
  log(std::string("receiving as '") + config_.peer_id + "', " +
      (config_.bind ? "bound at " : "connecting to ") + peer_->endpoint());
  load_state();
}

NetworkReceiver::~NetworkReceiver() { join(); }

void NetworkReceiver::log(const std::string& line) const {
  shared_.log("[net:" + config_.stream + "] " + line);
}

void NetworkReceiver::add_consumer(const std::string& endpoint, int high_water_mark) {
  zmq::socket_t push(context_, zmq::socket_type::push);
  push.set(zmq::sockopt::sndhwm, high_water_mark);
  push.set(zmq::sockopt::sndtimeo, 100);
  push.set(zmq::sockopt::linger, 0);
  push.connect(endpoint);
  consumers_.push_back(std::move(push));
}

void NetworkReceiver::start() {
  thread_ = start_run_thread([this] { run(); });
}

void NetworkReceiver::join() {
  if (thread_.joinable()) thread_.join();
}

void NetworkReceiver::run() {
  try {
    loop();
  } catch (const std::exception& e) {
    shared_.fail("(network) " + config_.stream, e.what());
  }
  log("received: " + summary(stats_));
}

void NetworkReceiver::send_resume(Producer& p) {
  auto resume = control(wire::WireHeader::RESUME, config_, wire::WireHeader::RECEIVER);
  resume.set_session(p.session);
  resume.set_has_position(p.has_position);
  resume.set_next_sequence(p.next_sequence);
  if (checkpoints_ != nullptr) {
    // What the committed checkpoint needs, or a reconnect would let the
    // sender forget everything below next_sequence.
    resume.set_has_retain(true);
    resume.set_retain_from(retain_for(p));
  }
  peer_->send(p.route, resume, nullptr);
  p.last_resume = std::chrono::steady_clock::now();
}

// A run never mixes two sessions of one producer: once it has samples of
// one, a restarted sender's new session (its indices start at 0 again)
// would splice two records into one stream. Its part ends here instead,
// said in the log, in network.json and in run.json (the run is partial).
void NetworkReceiver::end_at_session_break(Producer& p) {
  if (p.ended && !p.session_broken) {
    // Its session ended whole before the restart: nothing of it is missing.
    log("producer '" + p.id + "' ended its stream, then came back with a new session (a " +
        "restarted sender); the new session is not taken into this run");
    p.session_broken = true;
  }
  if (!p.session_broken) {
    const std::string why =
        "producer '" + p.id + "' came back with a new session (a restarted sender) after sample " +
        std::to_string(p.next_sample) + " of the one this run was receiving; a run never mixes " +
        "two sessions, so its part of stream '" + config_.stream + "' ends at sample " +
        std::to_string(p.next_sample) + " (run the receiving graph again to take the new session)";
    log(why);
    shared_.mark_partial("stream '" + config_.stream + "': " + why);
    stats_.session_breaks.push_back({p.id, p.next_sample});
    p.session_broken = true;
  }
  p.attached = false;
  p.confirmed = true;  // nothing more is expected of it
  if (!p.ended) {
    p.ended = true;
    ++ended_;
  }
}

// Whether a producer id arriving from `route` is a second sending graph
// with the same peer_id while the first is still connected. A reconnect
// (same instance) or a restart whose predecessor's connection is gone is not.
bool NetworkReceiver::attached_elsewhere(const Producer& p, const std::string& route,
                                         std::uint64_t instance) const {
  if (!p.attached || p.route == route || p.instance == 0 || instance == 0 ||
      p.instance == instance) {
    return false;
  }
  return peer_->send(p.route, control(wire::WireHeader::PING, config_, wire::WireHeader::RECEIVER),
                     nullptr) != PeerSocket::SendResult::kGone;
}

void NetworkReceiver::attach(Producer& p, const std::string& route, std::uint64_t session) {
  if (p.session_broken || (p.took_data && p.session != session)) {
    end_at_session_break(p);
    return;
  }
  if (p.attached || p.has_position || p.ended) ++stats_.reconnects;
  if (p.has_position && p.session != session) {
    log("producer '" + p.id + "' runs a new session: the saved position (sequence " +
        std::to_string(p.next_sequence) + ") belongs to its previous run and is dropped");
    p.has_position = false;
    p.check_position = false;
    p.next_sequence = 0;
    p.next_sample = 0;
    p.confirmed = false;
    if (p.ended) {
      p.ended = false;
      --ended_;
    }
  }
  // A sender that comes back (a reconnect, or a restart resumed from its
  // own checkpoint) must go on where this receiver stands: the first
  // samples it takes are checked, and a jump is a reported gap.
  if (p.has_position && p.took_data) p.check_position = true;
  p.session = session;
  p.route = route;
  routes_[route] = p.id;
  p.attached = true;
  if (p.has_position) {
    log("producer '" + p.id + "': resuming from the saved position, sequence " +
        std::to_string(p.next_sequence) + ", sample " + std::to_string(p.next_sample));
  } else {
    log("producer '" + p.id +
        "': no saved position; starting from the oldest message it still buffers");
  }
  send_resume(p);
}

void NetworkReceiver::handle(PeerSocket::Incoming& in) {
  const auto& h = in.header;
  auto refuse = [&](const std::string& reason) {
    log("refused '" + h.producer_id() + "': " + reason);
    auto reply = control(wire::WireHeader::REFUSE, config_, wire::WireHeader::RECEIVER);
    reply.set_reason(reason);
    peer_->send(in.route, reply, nullptr);
    if (!config_.bind) throw std::runtime_error("the peer at " + config_.endpoint + ": " + reason);
  };
  if (h.kind() == wire::WireHeader::REFUSE) {
    throw std::runtime_error("refused by the sender at " + config_.endpoint + ": " + h.reason());
  }
  if (auto problem = version_problem(h); !problem.empty()) {
    refuse(problem);
    return;
  }
  switch (h.kind()) {
    case wire::WireHeader::HELLO:
    case wire::WireHeader::WELCOME: {
      const bool hello = h.kind() == wire::WireHeader::HELLO;
      if (hello != config_.bind) return;
      if (h.role() != wire::WireHeader::SENDER) {
        refuse("stream '" + config_.stream + "' is read at both ends (one graph must produce it)");
        return;
      }
      if (h.stream() != config_.stream) {
        refuse("this endpoint reads stream '" + config_.stream + "', not '" + h.stream() + "'");
        return;
      }
      if (const auto problem = peer_id_problem(h.producer_id())) {
        refuse(*problem);
        return;
      }
      Producer& p = producers_[h.producer_id()];
      p.id = h.producer_id();
      if (attached_elsewhere(p, in.route, h.instance())) {
        refuse(peer_id_taken("sender", p.id, config_.stream));
        return;
      }
      if (hello) {
        auto welcome = control(wire::WireHeader::WELCOME, config_, wire::WireHeader::RECEIVER);
        welcome.set_instance(instance_);
        peer_->send(in.route, welcome, nullptr);
      }
      p.instance = h.instance();
      p.sender_minor = h.protocol_minor();
      p.sender_replay_bytes = h.replay_bytes();
      p.sender_drops_oldest = h.drops_oldest();
      if (checkpoints_ != nullptr) check_sender_keeps(p, h.replay_seconds());
      attach(p, in.route, h.session());
      break;
    }
    case wire::WireHeader::BYE: {
      auto r = routes_.find(in.route);
      if (r == routes_.end()) return;
      producers_[r->second].confirmed = true;
      break;
    }
    case wire::WireHeader::DATA: {
      auto r = routes_.find(in.route);
      if (r == routes_.end()) return;  // before the handshake: the sender resends anyway
      Producer& p = producers_[r->second];
      if (!p.attached || h.session() != p.session) return;
      on_data(p, in);
      break;
    }
    default:
      break;
  }
}

// Where a DATA message's envelopes stand against what this receiver holds.
// `seq` is the envelope's sequence; true when it is the next one and is to
// be taken (a marked gap before it is recorded), false to skip it.
bool NetworkReceiver::admit(Producer& p, const wire::WireHeader& h, std::uint64_t seq,
                            bool first_of_message, bool& resume) {
  if (p.has_position && seq < p.next_sequence) {
    ++stats_.duplicates;
    ++p.unacked;  // acknowledging again lets the sender move on
    return false;
  }
  const std::uint64_t expected = p.has_position ? p.next_sequence : 0;
  if (seq == expected) return true;
  if (!first_of_message || !h.gap()) {
    // Lost in transit (a connection died with messages in it): ask the
    // sender to go back rather than accept a hole.
    resume = true;
    return false;
  }
  const std::uint64_t from = p.has_position ? p.next_sample : h.stream_first_sample();
  const std::uint64_t to = h.first_sample();
  p.check_position = false;  // this is the account of the saved position's gap
  record_gap(p, from, to,
             ", sequences " + std::to_string(expected) + ".." + std::to_string(seq - 1) +
                 ": they left the sender's replay buffer before this receiver had them");
  p.next_sample = to;  // the gap is accounted for: the next sample is where it ends
  return true;
}

// Counted, listed (the first kMaxGapRanges) and logged with its cause.
void NetworkReceiver::record_gap(const Producer& p, std::uint64_t from, std::uint64_t to,
                                 const std::string& cause) {
  const std::uint64_t lost = to > from ? to - from : 0;
  ++stats_.gaps;
  stats_.lost_samples += lost;
  if (stats_.gap_ranges.size() < LinkStats::kMaxGapRanges) {
    stats_.gap_ranges.push_back({p.id, from, std::max(from, to)});
  }
  log("gap: producer '" + p.id + "' lost samples [" + std::to_string(from) + ", " +
      std::to_string(to) + ") = " + std::to_string(lost) + " samples" + cause);
}

// The position moves past an envelope taken; a model (no samples) leaves
// the sample position where it is.

void NetworkReceiver::advance(Producer& p, std::uint64_t seq, std::uint64_t first_sample,
                              std::uint64_t samples) {
  if (samples > 0) {
    if (p.check_position) {
      check_saved_position(p, seq, first_sample);
    } else if (p.took_data && first_sample != p.next_sample) {
      check_continuity(p, seq, first_sample);
    }
    p.took_data = true;
  }
  p.has_position = true;
  p.next_sequence = seq + 1;
  if (samples > 0) p.next_sample = first_sample + samples;
  ++p.unacked;
  state_dirty_ = true;
}

void NetworkReceiver::on_data(Producer& p, PeerSocket::Incoming& in) {
  const auto& h = in.header;
  ++stats_.wire_messages;
  stats_.wire_bytes += in.bytes;
  p.unacked_bytes += in.bytes;
  if (!in.has_payload) throw std::runtime_error("data message without payload from '" + p.id + "'");
  if (h.messages() > 1) {
    on_joined_data(p, in);
    return;
  }
  const std::uint64_t seq = h.sequence();
  bool resume = false;
  if (!admit(p, h, seq, true, resume)) {
    if (resume && std::chrono::steady_clock::now() - p.last_resume > kResumeRetry) send_resume(p);
    return;
  }
  // The header's account (what positions, acknowledgements and gaps are
  // kept by) must be the batch's own, or the log and network.json would
  // count samples that were never there.
  if (const auto summary = summarize_envelope(in.payload);
      summary && summary->body == msg::Envelope::kBatch &&
      (summary->first_index != h.first_sample() || summary->samples != h.samples())) {
    throw std::runtime_error(
        "data message " + std::to_string(seq) + " of producer '" + p.id + "' says samples [" +
        std::to_string(h.first_sample()) + ", " + std::to_string(h.first_sample() + h.samples()) +
        ") in its header, but its batch holds [" + std::to_string(summary->first_index) + ", " +
        std::to_string(summary->first_index + summary->samples) + ")");
  }
  advance(p, seq, h.first_sample(), h.samples());
  if (h.end()) {
    p.ended = true;
    ++ended_;
    log("producer '" + p.id + "' ended its stream after sample " + std::to_string(p.next_sample));
    return;
  }
  ++stats_.messages;
  stats_.samples += h.samples();
  // Passed on as it arrived (no copy): the local side numbers what it
  // reads, in the order this thread forwards it.
  forward(in.payload);
}

namespace {

// One received payload of several envelopes, shared by the messages that
// hand each envelope on, so none is copied; the last one frees it.
struct JoinedPayload {
  zmq::message_t bytes;
  std::atomic<std::size_t> refs{1};
  void unref() {
    if (refs.fetch_sub(1, std::memory_order_acq_rel) == 1) delete this;
  }
  static void release(void*, void* hint) { static_cast<JoinedPayload*>(hint)->unref(); }
  struct Unref {
    void operator()(JoinedPayload* joined) const { joined->unref(); }
  };
};

}  // namespace

void NetworkReceiver::on_joined_data(Producer& p, PeerSocket::Incoming& in) {
  const auto& h = in.header;
  // Moved first, split after: a small message keeps its bytes inside the
  // message object itself, so they move with it.
  auto* joined = new JoinedPayload{std::move(in.payload)};
  const std::unique_ptr<JoinedPayload, JoinedPayload::Unref> ours(joined);  // our reference
  const auto parts = split_envelopes(
      {static_cast<const std::uint8_t*>(joined->bytes.data()), joined->bytes.size()}, h.messages());
  if (parts.empty()) {
    throw std::runtime_error("malformed data message from '" + p.id + "': not " +
                             std::to_string(h.messages()) + " envelopes in " +
                             std::to_string(joined->bytes.size()) + " bytes");
  }
  bool resume = false;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::uint64_t seq = h.sequence() + i;
    if (!admit(p, h, seq, i == 0, resume)) {
      if (resume) break;
      continue;
    }
    zmq::message_t part(const_cast<std::uint8_t*>(parts[i].data()), parts[i].size(),
                        &JoinedPayload::release, joined);
    joined->refs.fetch_add(1, std::memory_order_relaxed);
    const auto summary = summarize_envelope(part);
    // An envelope the summary cannot read still goes on: the graph's input
    // refuses it with its size, as it does a single one.
    const std::uint64_t samples = summary ? summary->samples : 0;
    advance(p, seq, summary ? summary->first_index : 0, samples);
    ++stats_.messages;
    stats_.samples += samples;
    forward(part);
  }
  if (resume && std::chrono::steady_clock::now() - p.last_resume > kResumeRetry) send_resume(p);
}

void NetworkReceiver::forward(zmq::message_t& envelope) {
  handoff_release(envelope);
  for (std::size_t i = 0; i < consumers_.size(); ++i) {
    zmq::message_t copy;
    const bool last = i + 1 == consumers_.size();
    if (!last) copy.copy(envelope);
    zmq::message_t& to_send = last ? envelope : copy;
    while (!consumers_[i].send(to_send, zmq::send_flags::none)) {
      if (shared_.abort) return;
    }
  }
}

void NetworkReceiver::forward_end() {
  msg::EndOfStream end;
  end.set_samples(stats_.samples);
  zmq::message_t message = encode_envelope(0, end);
  forward(message);
}

wire::WireHeader NetworkReceiver::hello_header() const {
  auto hello = control(wire::WireHeader::HELLO, config_, wire::WireHeader::RECEIVER);
  hello.set_instance(instance_);
  return hello;
}

void NetworkReceiver::loop() {
  std::vector<zmq::pollitem_t> items;
  PeerSocket::Incoming in;
  while (!shared_.abort) {
    if (shared_.stopping()) {
      if (end_forwarded_) return;  // everything was received and forwarded
      log("stopped by signal: ending the local stream; the position is kept");
      // What this run received is less than the stream its senders send:
      // partial, not complete (and, under checkpoints, kept for --resume,
      // which the senders' replay buffers serve from the saved position).
      if (ended_ < config_.producers) {
        std::string open;
        std::uint32_t seen = ended_;
        for (const auto& [id, p] : producers_) {
          if (p.ended) continue;
          open += (open.empty() ? "'" : ", '") + id + "'";
          ++seen;
        }
        if (config_.producers > seen) {
          open += (open.empty() ? "" : " and ") + std::to_string(config_.producers - seen) +
                  " that never connected";
        }
        shared_.mark_partial("stream '" + config_.stream + "': stopped by a signal after " +
                             std::to_string(stats_.samples) +
                             " samples, before the end of stream of producer(s) " + open);
      }
      acknowledge(true);
      forward_end();
      end_forwarded_ = true;
      return;
    }
    items.clear();
    peer_->add_poll_items(items, true);
    zmq::poll(items.data(), items.size(), poll_timeout(std::chrono::steady_clock::now()));
    for (auto event : peer_->events()) {
      if (config_.bind) continue;
      if (event == PeerSocket::Event::kHandshake) {
        hello_pending_ = true;
      } else {
        for (auto& [id, p] : producers_) p.attached = false;
        if (const auto line =
                repeated_.pass("connection to " + config_.endpoint + " lost; reconnecting",
                               std::chrono::steady_clock::now())) {
          log(*line);
        }
      }
    }
    if (hello_pending_ &&
        peer_->send("", hello_header(), nullptr) == PeerSocket::SendResult::kSent) {
      hello_pending_ = false;
    }
    for (int i = 0; i < 256 && peer_->receive(in); ++i) handle(in);
    if (checkpoints_ != nullptr) step_checkpoints();
    acknowledge(false);
    const auto now = std::chrono::steady_clock::now();
    if (!closing_deadline_ && ended_ >= config_.producers) {
      // Under checkpoints the end waits for a last marker, and the sender
      // for that checkpoint's commit (receiver_checkpoint.cpp).
      if (!end_forwarded_ && ready_to_end()) {
        acknowledge(true);
        forward_end();
        end_forwarded_ = true;
      }
      if (end_forwarded_ && end_released()) {
        acknowledge(true);
        closing_deadline_ = now + std::chrono::milliseconds(config_.drain_timeout_ms);
      }
    }
    if (closing_deadline_ && closed(now)) return;
  }
}

}  // namespace driftflow::net
