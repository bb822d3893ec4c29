#pragma once
// The sending end of a network stream. The producing node writes
// Envelopes into an inproc link as it would to a local consumer; this
// end's thread keeps them in a bounded replay buffer, serves every
// receiver from its own cursor, trims what all receivers acknowledged,
// and resends from a receiver's position after a reconnect or a restart.
#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <thread>
#include <zmq.hpp>

#include "driftflow/messages.pb.h"
#include "net/protocol.hpp"
#include "net/repeat_limiter.hpp"
#include "net/socket.hpp"
#include "runtime/run_state.hpp"
#include "runtime/stream_checkpoints.hpp"
#include "runtime/wire_buffers.hpp"

namespace driftflow::net {

class NetworkSender {
 public:
  NetworkSender(zmq::context_t& context, StreamConfig config, RunShared& shared, ZapHandler* zap,
                int high_water_mark);
  ~NetworkSender();

  // The socket the producer node sends into (connected here, on the
  // engine thread).
  zmq::socket_t producer_link(int high_water_mark);
  // Checkpoints (sender_checkpoint.cpp, docs/checkpoint.md): the
  // producer's markers come through the inproc link; this end's state at a
  // marker (its session and position) is handed over as participant
  // `participant` once no receiver needs anything before the marker again
  // (it holds it, or its own committed checkpoint covers it), so a sending
  // graph resumed from it goes on with the same session and the receivers
  // see each message once. Before start().
  void take_part_in_checkpoints(StreamCheckpoints& checkpoints, std::size_t participant);
  void restore_position(std::span<const std::byte> position);
  void start();
  void join();
  const LinkStats& stats() const { return stats_; }
  const std::string& endpoint() const { return peer_->endpoint(); }  // wildcard resolved
  const StreamConfig& config() const { return config_; }

 private:
  struct Entry {
    std::uint64_t sequence = 0;
    std::uint64_t first_sample = 0;
    std::uint64_t samples = 0;
    bool end = false;
    std::size_t bytes = 0;
    std::uint64_t offset = 0;  // bytes of the stream's messages before this one
    zmq::message_t payload;
  };
  struct Session {
    std::string id;         // the receiver's peer id
    std::string route;      // its current routing id (bound side)
    bool attached = false;  // RESUME received on the current connection
    bool counted = false;   // ever attached: its acknowledgements trim the buffer
    bool complete = false;  // acknowledged the end of stream
    bool left = false;      // complete, heard BYE and disconnected
    std::chrono::steady_clock::time_point last_bye{};
    std::uint64_t cursor = 0;    // next sequence to send
    std::uint64_t expected = 0;  // what the receiver expects next from us
    // Every sequence below may leave the buffer: the receiver holds it, and
    // its committed checkpoint (if it takes them) needs nothing before it.
    std::uint64_t acked = 0;
    std::uint64_t high_sent = 0;
    // Where the send window starts: the cursor at RESUME, then each
    // acknowledgement (`acked` may be a restarted receiver's old one).
    std::uint64_t window_start = 0;
    std::uint32_t minor = 0;     // the receiver's protocol minor version
    std::uint64_t instance = 0;  // the receiving object's id (WireHeader::instance)
  };

  void run();
  void loop();
  void take_from_producer();
  void append(zmq::message_t envelope);
  bool over_limit() const;
  void describe_replay_buffer(wire::WireHeader& header) const;
  void make_room();
  std::uint64_t lowest(std::uint64_t Session::*field) const;
  void handle(PeerSocket::Incoming& in);
  void confirm_if_complete(Session& s);
  void send_byes();
  void on_events();
  void pump();
  // Sends the buffered entries [cursor, cursor + count) to `s` as one wire
  // message; false when the socket is busy or the receiver gone.
  bool send_entries(Session& s, std::size_t first, std::size_t count);
  std::size_t coalescable(const Session& s, std::size_t first) const;
  // Bytes sent to `s` and not acknowledged (what ZeroMQ and TCP hold).
  std::uint64_t in_flight(const Session& s) const;
  zmq::message_t join_envelopes(std::size_t first, std::size_t count);
  bool done();
  void take_marker(const zmq::message_t& id_frame);
  void deliver_covered_markers();
  std::vector<std::byte> position() const;
  void log(const std::string& line) const;

  zmq::context_t& context_;
  StreamConfig config_;
  RunShared& shared_;
  std::string inproc_;
  zmq::socket_t pull_;
  std::unique_ptr<PeerSocket> peer_;
  std::thread thread_;

  std::deque<Entry> buffer_;
  std::size_t buffer_bytes_ = 0;
  std::uint64_t buffer_samples_ = 0;
  std::uint64_t max_samples_ = 0;  // from replay_seconds once the rate is known
  std::uint64_t next_sequence_ = 0;
  std::uint64_t stream_bytes_ = 0;  // of every message appended so far
  std::uint64_t next_sample_ = 0;
  std::uint64_t stream_first_sample_ = 0;
  bool have_first_sample_ = false;
  bool producer_ended_ = false;
  std::uint64_t end_sequence_ = 0;
  std::uint64_t session_ = 0;
  const std::uint64_t instance_ = new_instance_id();
  bool hello_pending_ = false;                 // connecting side: say HELLO on the new connection
  std::map<std::string, Session> sessions_;    // by peer id
  std::map<std::string, std::string> routes_;  // routing id -> peer id
  std::uint64_t drop_logged_ = 0;
  std::chrono::steady_clock::time_point last_drop_log_{};
  std::optional<std::chrono::steady_clock::time_point> drain_deadline_;
  std::optional<std::chrono::steady_clock::time_point> bye_deadline_;
  wire::WireHeader header_;
  LinkStats stats_;
  RepeatLimiter repeated_;  // reconnects of a peer that keeps failing
  struct Marker {
    std::uint64_t id = 0;
    std::uint64_t sequence = 0;  // every message before it belongs to the checkpoint
    std::vector<std::byte> position;
  };
  StreamCheckpoints* checkpoints_ = nullptr;
  std::size_t participant_ = 0;
  std::deque<Marker> markers_;  // taken from the producer, not yet held by every receiver
  // Buffers of coalesced messages (several envelopes in one payload).
  std::unique_ptr<WireBuffers, WireBuffersDeleter> buffers_{new WireBuffers};
};

}  // namespace driftflow::net
