#pragma once
// The receiving end of a network stream: a source for the local graph.
// Its thread takes messages from one or several producers (fan-in keeps
// them apart by producer id), drops duplicates, reports gaps with their
// exact sample range, forwards everything else in order to the local
// consumers (as it arrived: the local side numbers what it reads; a joined
// message's envelopes one by one, without a copy), acknowledges, and
// keeps its position in an optional state file so a restart resumes.
#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>
#include <zmq.hpp>

#include "net/protocol.hpp"
#include "net/repeat_limiter.hpp"
#include "net/socket.hpp"
#include "runtime/run_state.hpp"
#include "runtime/stream_checkpoints.hpp"

namespace driftflow::net {

class NetworkReceiver {
 public:
  NetworkReceiver(zmq::context_t& context, StreamConfig config, RunShared& shared, ZapHandler* zap);
  ~NetworkReceiver();

  // A local consumer's inproc endpoint (already bound by the engine).
  void add_consumer(const std::string& endpoint, int high_water_mark);
  // Checkpoints (receiver_checkpoint.cpp, docs/checkpoint.md): this
  // receiver puts the run's markers into its stream, each followed by its
  // position at that point (a second frame: [id, position]), and asks the
  // sender to keep what the last committed checkpoint needs. The position
  // then comes from the checkpoint, not from the state file. Before start().
  void take_part_in_checkpoints(StreamCheckpoints& checkpoints, std::uint64_t first_id);
  // The position a marker carried, from a committed checkpoint.
  void restore_position(std::span<const std::byte> position);
  void start();
  void join();
  const LinkStats& stats() const { return stats_; }
  const std::string& endpoint() const { return peer_->endpoint(); }  // wildcard resolved
  const StreamConfig& config() const { return config_; }

 private:
  struct Producer {
    std::string id;
    std::string route;
    std::uint64_t session = 0;
    bool attached = false;      // RESUME sent on the current connection
    bool has_position = false;  // next_* are meaningful
    std::uint64_t next_sequence = 0;
    std::uint64_t next_sample = 0;
    bool ended = false;
    bool confirmed = false;      // BYE: the sender has our acknowledgement of its end
    std::uint64_t instance = 0;  // the sending object's id (WireHeader::instance)
    bool took_data = false;      // this run has taken samples of `session`
    // Resumed from the state file: the first samples taken must start at
    // next_sample (a later start is a gap, an earlier one a foreign file).
    bool check_position = false;
    bool session_broken = false;  // came back with a new session: its part has ended
    // What the last acknowledgement said the sender must keep (checkpoints).
    std::uint64_t retain_sent = 0;
    bool retain_said = false;
    std::uint32_t sender_minor = 0;
    std::uint64_t sender_replay_bytes = 0;  // 0: not said (before 1.3)
    bool sender_drops_oldest = false;
    std::uint32_t unacked = 0;
    std::uint64_t unacked_bytes = 0;
    std::chrono::steady_clock::time_point last_ack{};
    std::chrono::steady_clock::time_point last_resume{};
  };

  void run();
  void loop();
  void handle(PeerSocket::Incoming& in);
  void attach(Producer& p, const std::string& route, std::uint64_t session);
  void end_at_session_break(Producer& p);
  bool attached_elsewhere(const Producer& p, const std::string& route,
                          std::uint64_t instance) const;
  void check_saved_position(Producer& p, std::uint64_t seq, std::uint64_t first_sample);
  void check_continuity(Producer& p, std::uint64_t seq, std::uint64_t first_sample);
  void record_gap(const Producer& p, std::uint64_t from, std::uint64_t to,
                  const std::string& cause);
  void on_data(Producer& p, PeerSocket::Incoming& in);
  void on_joined_data(Producer& p, PeerSocket::Incoming& in);
  bool admit(Producer& p, const wire::WireHeader& h, std::uint64_t seq, bool first_of_message,
             bool& resume);
  void advance(Producer& p, std::uint64_t seq, std::uint64_t first_sample, std::uint64_t samples);
  void send_resume(Producer& p);
  wire::WireHeader hello_header() const;
  void acknowledge(bool force);
  bool acknowledgement_due(const Producer& p, std::chrono::steady_clock::time_point now,
                           bool force) const;
  std::chrono::milliseconds poll_timeout(std::chrono::steady_clock::time_point now) const;
  bool closed(std::chrono::steady_clock::time_point now);
  void forward(zmq::message_t& envelope);
  void forward_end();
  void forward_frames(zmq::message_t& first, zmq::message_t& second);
  // Checkpoints: a marker when one is due; what the committed ones let
  // the sender forget; the last marker before the end, and whether the
  // end is covered so the sender may let go of everything.
  void step_checkpoints();
  void inject_marker(std::uint64_t id);
  void note_commits();
  bool ready_to_end();
  bool end_released();
  std::uint64_t retain_for(const Producer& p) const;
  std::uint64_t early_checkpoint_bytes() const;
  void check_replay_room(std::uint64_t interval_bytes);
  void check_sender_keeps(const Producer& p, double replay_seconds) const;
  std::vector<std::byte> position() const;
  void load_state();
  void save_state();
  void log(const std::string& line) const;

  zmq::context_t& context_;
  StreamConfig config_;
  RunShared& shared_;
  std::unique_ptr<PeerSocket> peer_;
  std::vector<zmq::socket_t> consumers_;
  std::thread thread_;
  const std::uint64_t instance_ = new_instance_id();
  std::map<std::string, Producer> producers_;  // by producer id
  std::map<std::string, std::string> routes_;  // routing id -> producer id
  bool hello_pending_ = false;
  std::uint32_t ended_ = 0;
  // Set once every producer ended: the end is forwarded, and the link
  // stays up until each sender confirmed our last acknowledgement (BYE) or
  // drain_timeout_ms passed, so a lost final ACK does not leave a sender
  // waiting for a receiver that is gone.
  std::optional<std::chrono::steady_clock::time_point> closing_deadline_;
  bool state_dirty_ = false;
  LinkStats stats_;
  RepeatLimiter repeated_;  // reconnects of a peer that keeps failing

  struct Marker {
    std::uint64_t id = 0;
    std::map<std::string, std::uint64_t> next_sequence;  // by producer
    std::uint64_t wire_bytes = 0;                        // received by then
  };
  StreamCheckpoints* checkpoints_ = nullptr;
  std::uint64_t marker_last_ = 0;                // the last marker injected
  std::uint64_t marker_wire_bytes_ = 0;          // received when it was
  std::deque<Marker> markers_;                   // injected, not yet committed
  std::map<std::string, std::uint64_t> retain_;  // the committed checkpoint's positions
  std::uint64_t committed_wire_bytes_ = 0;
  bool replay_room_warned_ = false;
  int crowded_commits_ = 0;  // commits in a row whose interval nearly filled a sender's buffer
  static constexpr std::uint64_t kNoFinalMarker = UINT64_MAX;
  std::uint64_t final_marker_ = 0;  // the marker just before the end
  bool end_forwarded_ = false;
  bool end_released_ = false;        // the sender may let go of everything
  bool retention_released_ = false;  // no more checkpoints: nothing is retained
  bool end_restored_ = false;        // resumed after the whole stream had arrived
};

}  // namespace driftflow::net
