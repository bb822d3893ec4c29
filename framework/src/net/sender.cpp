#include "net/sender.hpp"

#include <algorithm>
#include <atomic>
#include <random>

#include "driftflow/run_thread.hpp"
#include "runtime/envelope_codec.hpp"
#include "runtime/tsan_handoff.hpp"

namespace driftflow::net {
namespace {

constexpr int kTakePerRound = 64;  // messages taken from the producer per loop round
constexpr auto kIdlePoll = std::chrono::milliseconds(20);
constexpr auto kByeInterval = std::chrono::milliseconds(5);
constexpr auto kByeWait = std::chrono::milliseconds(2000);

std::uint64_t random_session() {
  std::random_device device;
  std::uint64_t value = (static_cast<std::uint64_t>(device()) << 32) ^ device();
  return value == 0 ? 1 : value;
}

}  // namespace

NetworkSender::NetworkSender(zmq::context_t& context, StreamConfig config, RunShared& shared,
                             ZapHandler* zap, int high_water_mark)
    : context_(context),
      config_(std::move(config)),
      shared_(shared),
      pull_(context, zmq::socket_type::pull),
      session_(random_session()) {
  static std::atomic<unsigned> counter{0};
  inproc_ = "inproc://driftflow-net/out/" + config_.stream + "/" + std::to_string(counter++);
  pull_.set(zmq::sockopt::rcvhwm, high_water_mark);
  pull_.set(zmq::sockopt::linger, 0);
  pull_.bind(inproc_);
  peer_ = std::make_unique<PeerSocket>(context, config_, PeerSocket::Role::kSender, zap,
                                       [this](const std::string& line) { log(line); });
  header_.set_protocol_major(kProtocolMajor);
  header_.set_protocol_minor(kProtocolMinor);
  header_.set_kind(wire::WireHeader::DATA);
  header_.set_stream(config_.stream);
  header_.set_producer_id(config_.peer_id);
  header_.set_session(session_);
  header_.set_clock_domain(config_.clock_domain);
  if (!config_.secure()) {
    log("warning: insecure: anyone who reaches " + peer_->endpoint() + " can read this stream");
  }
  log(std::string("sending as '") + config_.peer_id + "', " +
      (config_.bind ? "bound at " : "connecting to ") + peer_->endpoint());
}

NetworkSender::~NetworkSender() { join(); }

void NetworkSender::log(const std::string& line) const {
  shared_.log("[net:" + config_.stream + "] " + line);
}

zmq::socket_t NetworkSender::producer_link(int high_water_mark) {
  zmq::socket_t push(context_, zmq::socket_type::push);
  push.set(zmq::sockopt::sndhwm, high_water_mark);
  push.set(zmq::sockopt::sndtimeo, 100);
  push.set(zmq::sockopt::linger, 0);
  push.connect(inproc_);
  return push;
}

void NetworkSender::start() {
  thread_ = start_run_thread([this] { run(); });
}

void NetworkSender::join() {
  if (thread_.joinable()) thread_.join();
}

void NetworkSender::run() {
  try {
    loop();
  } catch (const std::exception& e) {
    shared_.fail("(network) " + config_.stream, e.what());
  }
  // What the graph handed on is counted whether or not a receiver took it:
  // a stream that reached no one says so first.
  const bool reached_no_one = stats_.messages > 0 && stats_.wire_bytes == 0;
  log(std::string(reached_no_one ? "sent: nothing, no receiver took the stream; queued "
                                 : "sent: ") +
      summary(stats_));
}

void NetworkSender::describe_replay_buffer(wire::WireHeader& header) const {
  header.set_replay_bytes(config_.replay_bytes);
  header.set_drops_oldest(config_.backpressure == Backpressure::kDropOldest);
  header.set_replay_seconds(config_.replay_seconds);
}

bool NetworkSender::over_limit() const {
  if (buffer_bytes_ > config_.replay_bytes) return true;
  if (max_samples_ == 0 || buffer_samples_ <= max_samples_) return false;
  // Under drop_oldest the bound is exactly what was asked for: it says how
  // much to keep before losing the oldest. Under block nothing is lost by
  // holding more, so what is in flight is not limited below kInFlightBytes.
  return config_.backpressure == Backpressure::kDropOldest ||
         buffer_bytes_ > std::min<std::uint64_t>(kInFlightBytes, config_.replay_bytes);
}

// The lowest `field` over the receivers that ever attached (0 with none).
std::uint64_t NetworkSender::lowest(std::uint64_t Session::*field) const {
  std::uint64_t value = UINT64_MAX;
  bool any = false;
  for (const auto& [id, s] : sessions_) {
    if (!s.counted) continue;
    any = true;
    value = std::min(value, s.*field);
  }
  return any ? value : 0;
}

// Acknowledged entries stay while there is room, so a receiver that comes
// back without a saved position still finds the oldest samples.
void NetworkSender::make_room() {
  const std::uint64_t acked = lowest(&Session::acked);
  while (over_limit() && !buffer_.empty() && buffer_.front().sequence < acked) {
    buffer_bytes_ -= buffer_.front().bytes;
    buffer_samples_ -= buffer_.front().samples;
    buffer_.pop_front();
  }
}

void NetworkSender::append(zmq::message_t envelope) {
  // The node has just encoded this envelope: read its header fields, not
  // its values.
  const auto summary = summarize_envelope(envelope);
  if (!summary) throw std::runtime_error("undecodable envelope from the producing node");
  Entry entry;
  entry.sequence = summary->sequence;
  if (entry.sequence != next_sequence_) {
    throw std::logic_error("producer sequence " + std::to_string(entry.sequence) + ", expected " +
                           std::to_string(next_sequence_));
  }
  ++next_sequence_;
  entry.first_sample = next_sample_;
  if (summary->body == msg::Envelope::kBatch) {
    entry.first_sample = summary->first_index;
    entry.samples = summary->samples;
    next_sample_ = entry.first_sample + entry.samples;
    if (max_samples_ == 0 && summary->sample_rate_hz > 0) {
      max_samples_ = static_cast<std::uint64_t>(config_.replay_seconds * summary->sample_rate_hz);
      if (max_samples_ == 0) max_samples_ = 1;
    }
  } else if (summary->body == msg::Envelope::kModel) {
    entry.first_sample = summary->first_index;
  }
  if (!have_first_sample_) {
    stream_first_sample_ = entry.first_sample;
    have_first_sample_ = true;
  }
  entry.end = summary->body == msg::Envelope::kEnd;
  if (entry.end) {
    producer_ended_ = true;
    end_sequence_ = entry.sequence;
  }
  entry.bytes = envelope.size();
  entry.offset = stream_bytes_;
  stream_bytes_ += entry.bytes;
  entry.payload = std::move(envelope);
  ++stats_.messages;
  stats_.samples += entry.samples;
  buffer_bytes_ += entry.bytes;
  buffer_samples_ += entry.samples;
  buffer_.push_back(std::move(entry));
  if (config_.backpressure != Backpressure::kDropOldest) return;
  make_room();
  const std::uint64_t acked = lowest(&Session::acked);
  const std::uint64_t sent = lowest(&Session::high_sent);
  while (over_limit() && buffer_.size() > 1) {
    const Entry& old = buffer_.front();
    if (old.sequence >= acked) {
      ++stats_.dropped_messages;
      stats_.dropped_samples += old.samples;
    }
    if (old.sequence >= sent) stats_.dropped_unsent_samples += old.samples;
    buffer_bytes_ -= old.bytes;
    buffer_samples_ -= old.samples;
    buffer_.pop_front();
  }
}

void NetworkSender::take_from_producer() {
  for (int i = 0; i < kTakePerRound && !producer_ended_; ++i) {
    if (config_.backpressure == Backpressure::kBlock) {
      make_room();
      if (over_limit()) return;  // the producer waits at the inproc high-water mark
    }
    zmq::message_t envelope;
    if (!pull_.recv(envelope, zmq::recv_flags::dontwait)) return;
    handoff_acquire(envelope);
    if (envelope.more()) {
      take_marker(envelope);  // [id, empty]: a checkpoint marker
      continue;
    }
    append(std::move(envelope));
  }
}

void NetworkSender::handle(PeerSocket::Incoming& in) {
  const auto& h = in.header;
  const std::string who = h.producer_id().empty() ? "a peer" : "'" + h.producer_id() + "'";
  auto refuse = [&](const std::string& reason) {
    log("refused " + who + ": " + reason);
    auto reply = control(wire::WireHeader::REFUSE, config_, wire::WireHeader::SENDER);
    reply.set_reason(reason);
    peer_->send(in.route, reply, nullptr);
  };
  if (auto problem = version_problem(h); !problem.empty()) {
    if (h.kind() == wire::WireHeader::REFUSE) {
      throw std::runtime_error("refused by the receiver: " + h.reason());
    }
    refuse(problem);
    if (!config_.bind) throw std::runtime_error(problem);
    return;
  }
  switch (h.kind()) {
    case wire::WireHeader::HELLO:
    case wire::WireHeader::WELCOME: {
      const bool hello = h.kind() == wire::WireHeader::HELLO;
      if (hello != config_.bind) return;  // out of place; ignore
      if (h.role() != wire::WireHeader::RECEIVER) {
        refuse("stream '" + config_.stream + "' is sent from both ends (check the graphs: one " +
               "side must read it)");
        if (!config_.bind)
          throw std::runtime_error("the peer at " + config_.endpoint + " also sends stream '" +
                                   config_.stream + "'");
        return;
      }
      if (h.stream() != config_.stream) {
        refuse("this endpoint carries stream '" + config_.stream + "', not '" + h.stream() + "'");
        if (!config_.bind)
          throw std::runtime_error("the peer at " + config_.endpoint + " reads stream '" +
                                   h.stream() + "'");
        return;
      }
      if (config_.float32 && h.protocol_minor() < kFloat32Minor) {
        // It would read float32 batches as empty ones: refuse, never lose.
        const std::string reason =
            "stream '" + config_.stream + "' is sent as float32 (protocol 1." +
            std::to_string(kFloat32Minor) + "); the receiver speaks 1." +
            std::to_string(h.protocol_minor()) + ": upgrade it, or send the stream as FLOAT64";
        refuse(reason);
        if (!config_.bind) throw std::runtime_error(reason);
        return;
      }
      auto [it, fresh] = sessions_.try_emplace(h.producer_id());
      Session& s = it->second;
      // The same receiver id from a second connection while the first is
      // open: two receiving graphs with one peer_id. Taking the second would
      // leave the first waiting forever; a reconnect (same instance) or a
      // restarted receiver (the old connection is gone) is taken as before.
      if (!fresh && s.attached && s.route != in.route && s.instance != 0 && h.instance() != 0 &&
          s.instance != h.instance() &&
          peer_->send(s.route, control(wire::WireHeader::PING, config_, wire::WireHeader::SENDER),
                      nullptr) != PeerSocket::SendResult::kGone) {
        refuse(peer_id_taken("receiver", s.id, config_.stream));
        return;
      }
      s.instance = h.instance();
      if (!fresh && s.counted) ++stats_.reconnects;
      s.id = h.producer_id();
      s.minor = h.protocol_minor();
      s.route = in.route;
      s.attached = false;
      routes_[in.route] = s.id;
      if (hello) {
        auto reply = control(wire::WireHeader::WELCOME, config_, wire::WireHeader::SENDER);
        reply.set_session(session_);
        reply.set_instance(instance_);
        describe_replay_buffer(reply);
        peer_->send(in.route, reply, nullptr);
      }
      break;
    }
    case wire::WireHeader::RESUME: {
      auto r = routes_.find(in.route);
      if (r == routes_.end()) return;
      Session& s = sessions_[r->second];
      const std::uint64_t oldest = buffer_.empty() ? next_sequence_ : buffer_.front().sequence;
      std::string from;
      if (h.has_position() && h.session() == session_) {
        s.cursor = std::max(h.next_sequence(), oldest);
        s.expected = h.next_sequence();
        // A checkpointing receiver's committed checkpoint may need less
        // than it holds (retain_from): only that may be forgotten.
        s.acked = std::max(s.acked, h.has_retain() ? h.retain_from() : h.next_sequence());
        from = "its saved position, sequence " + std::to_string(h.next_sequence());
      } else {
        s.cursor = oldest;
        s.expected = 0;
        from = "the oldest buffered message, sequence " + std::to_string(oldest);
      }
      if (s.cursor > s.expected)
        from += " (sequences below " + std::to_string(s.cursor) +
                " are no longer buffered: the receiver sees a gap)";
      s.window_start = s.cursor;
      s.attached = true;
      s.counted = true;
      log("receiver '" + s.id + "' attached; sending from " + from);
      confirm_if_complete(s);
      break;
    }
    case wire::WireHeader::ACK: {
      auto r = routes_.find(in.route);
      if (r == routes_.end()) return;
      Session& s = sessions_[r->second];
      // A checkpointing receiver (1.3) holds up to next_sequence but may
      // need to be sent everything from retain_from again after a crash:
      // the window moves, the buffer keeps what the checkpoint needs.
      s.acked = std::max(s.acked, h.has_retain() ? h.retain_from() : h.next_sequence());
      s.window_start = std::max(s.window_start, h.next_sequence());
      confirm_if_complete(s);
      break;
    }
    case wire::WireHeader::REFUSE:
      throw std::runtime_error("refused by the receiver at " + config_.endpoint + ": " +
                               h.reason());
    default:
      break;
  }
}

// A receiver that acknowledged the end hears BYE (again for every repeated
// acknowledgement), so it can exit knowing this sender will not wait for it.
void NetworkSender::confirm_if_complete(Session& s) {
  if (!producer_ended_ || s.acked <= end_sequence_) return;
  if (!s.complete) {
    s.complete = true;
    log("receiver '" + s.id + "' has the whole stream");
  }
  s.last_bye = {};  // answer this acknowledgement at once
  s.left = false;
}

// BYE is repeated until the receiver has gone (it leaves on the first it
// reads), so one lost with its connection is said again: a connecting
// socket with ZMQ_IMMEDIATE (as receivers of protocol 1.0 were) discards
// what it has not read when the peer closes. The bound side learns "gone"
// from the send, the connecting side from its socket monitor (on_events).
void NetworkSender::send_byes() {
  const auto now = std::chrono::steady_clock::now();
  for (auto& [id, s] : sessions_) {
    if (!s.complete || s.left || now - s.last_bye < kByeInterval) continue;
    const auto result = peer_->send(
        s.route, control(wire::WireHeader::BYE, config_, wire::WireHeader::SENDER), nullptr);
    if (result == PeerSocket::SendResult::kGone) s.left = true;
    if (result == PeerSocket::SendResult::kSent) s.last_bye = now;
  }
}

void NetworkSender::on_events() {
  for (auto event : peer_->events()) {
    if (config_.bind) continue;
    if (event == PeerSocket::Event::kHandshake) {
      hello_pending_ = true;
    } else {
      bool all_complete = !sessions_.empty();
      for (auto& [id, s] : sessions_) {
        s.attached = false;
        s.left = s.complete;
        all_complete = all_complete && s.complete;
      }
      if (!all_complete) {
        if (const auto line =
                repeated_.pass("connection to " + config_.endpoint + " lost; reconnecting",
                               std::chrono::steady_clock::now())) {
          log(*line);
        }
      }
    }
  }
  if (hello_pending_) {
    auto hello = control(wire::WireHeader::HELLO, config_, wire::WireHeader::SENDER);
    hello.set_session(session_);
    hello.set_instance(instance_);
    describe_replay_buffer(hello);
    if (peer_->send("", hello, nullptr) == PeerSocket::SendResult::kSent) hello_pending_ = false;
  }
}

bool NetworkSender::done() {
  if (!producer_ended_) return false;
  std::uint32_t complete = 0;
  std::uint32_t pending = 0;  // attached, without the whole stream
  bool staying = false;
  for (const auto& [id, s] : sessions_) {
    if (s.complete) ++complete;
    if (s.attached && !s.complete) ++pending;
    staying = staying || (s.complete && !s.left);
  }
  if (complete >= config_.receivers && pending == 0) {
    // The receivers hold everything: wait (bounded) until they have heard
    // BYE and gone, as send_byes() says why.
    const auto now = std::chrono::steady_clock::now();
    if (!bye_deadline_) {
      bye_deadline_ = now + std::min(kByeWait, std::chrono::milliseconds(config_.drain_timeout_ms));
    }
    return !staying || now >= *bye_deadline_;
  }
  if (shared_.stopping()) {
    const auto now = std::chrono::steady_clock::now();
    if (!drain_deadline_) {
      drain_deadline_ = now + std::chrono::milliseconds(config_.drain_timeout_ms);
    }
    if (now >= *drain_deadline_) {
      const std::uint32_t missing = config_.receivers - std::min(complete, config_.receivers);
      const std::string unacknowledged = std::to_string(next_sequence_ - lowest(&Session::acked)) +
                                         " messages were not acknowledged";
      if (missing > 0) {
        const std::string why = "stopped without the acknowledgement of " +
                                std::to_string(missing) + " receiver(s); " + unacknowledged;
        log(why);
        // What no receiver holds is not delivered: the run is not
        // complete, whatever its own nodes wrote (before: published as
        // complete).
        shared_.mark_partial("stream '" + config_.stream + "': " + why);
      } else {
        // The receivers the binding asks for hold everything; one more
        // that came along is not owed the stream.
        log("stopped without the acknowledgement of " + std::to_string(pending) +
            " receiver(s) beyond the " + std::to_string(config_.receivers) +
            " that hold the whole stream; " + unacknowledged + " by them");
      }
      return true;
    }
  }
  return false;
}

void NetworkSender::loop() {
  std::vector<zmq::pollitem_t> items;
  PeerSocket::Incoming in;
  while (!shared_.abort) {
    const bool room = config_.backpressure == Backpressure::kDropOldest || !over_limit();
    const bool want_producer = !producer_ended_ && room;
    items.clear();
    peer_->add_poll_items(items, true);
    items.push_back({pull_.handle(), 0, static_cast<short>(want_producer ? ZMQ_POLLIN : 0), 0});
    zmq::poll(items.data(), items.size(), bye_deadline_ ? kByeInterval : kIdlePoll);
    on_events();
    while (peer_->receive(in)) handle(in);
    take_from_producer();
    if (checkpoints_ != nullptr) deliver_covered_markers();
    pump();
    send_byes();
    const auto now = std::chrono::steady_clock::now();
    if (stats_.dropped_messages != drop_logged_ &&
        (now - last_drop_log_ > std::chrono::seconds(1) || producer_ended_)) {
      last_drop_log_ = now;
      log("replay buffer full (receiver absent or slow): dropped the oldest unacknowledged "
          "messages, " +
          std::to_string(stats_.dropped_samples) + " samples so far");
      drop_logged_ = stats_.dropped_messages;
    }
    if (done()) return;
  }
}

}  // namespace driftflow::net
