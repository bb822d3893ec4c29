#pragma once
// Where a stream enters the process: the network receiver's thread
// (net/receiver.hpp) forwards the Envelopes it accepted, as they arrived,
// into an inproc socket; this worker copies each batch's values straight
// from those bytes into a pooled Batch (a ModelUpdate is parsed), numbers
// the messages in the order they come, and hands them to the stream's
// consumers, which run on this thread when they read nothing else. Under
// checkpoints it passes the receiver's markers on, and its saved state is
// its own numbering and the receiver's position at the marker.
#include <memory>
#include <span>
#include <string>
#include <vector>
#include <zmq.hpp>

#include "engine/checkpoint_coordinator.hpp"
#include "engine/link.hpp"
#include "runtime/run_state.hpp"

namespace driftflow {

struct BatchView;

class NetworkInput {
 public:
  NetworkInput(std::string stream, zmq::socket_t socket, RunShared& shared);
  // A malformed message is reported as the first consumer's input error,
  // where it would have surfaced had the consumer decoded it.
  void add_link(std::unique_ptr<Link> link, const std::string& node, const std::string& port);
  const std::string& stream() const { return stream_; }
  // Participant `index` of the run's checkpoints.
  void take_part_in_checkpoints(CheckpointCoordinator& coordinator, std::size_t index);
  // From the state a marker saved: this input's numbering is restored, the
  // receiver's position returned (for NetworkReceiver::restore_position).
  std::vector<std::byte> restore_state(std::span<const std::byte> bytes);
  // The worker body; never throws (errors go to RunShared::fail).
  void run();
  std::unique_ptr<BatchPool> release_pool() { return std::move(pool_); }

 private:
  [[noreturn]] void refuse(const std::string& what) const;
  [[noreturn]] void refuse_non_finite(std::span<const double> values, const BatchView& wire) const;
  void handle(const zmq::message_t& message, bool& ended);
  void take_checkpoint(const zmq::message_t& id_frame);
  std::string stream_;
  zmq::socket_t socket_;
  RunShared& shared_;
  std::vector<std::unique_ptr<Link>> links_;
  std::unique_ptr<BatchPool> pool_ = std::make_unique<BatchPool>();
  msg::Envelope scratch_;  // reused so decoding allocates nothing in steady state
  std::uint64_t next_sequence_ = 0;
  CheckpointCoordinator* checkpoints_ = nullptr;
  std::size_t checkpoint_index_ = 0;
  std::string blame_node_;
  std::string where_;
};

}  // namespace driftflow
