#include "engine/network_input.hpp"

#include <chrono>
#include <cmath>
#include <cstring>

#include "driftflow/state_buffer.hpp"
#include "engine/finite_scan.hpp"
#include "engine/input_queues.hpp"
#include "engine/node_runner.hpp"
#include "runtime/envelope_codec.hpp"
#include "runtime/tsan_handoff.hpp"

namespace driftflow {
namespace {

constexpr auto kPollInterval = std::chrono::milliseconds(100);

}  // namespace

NetworkInput::NetworkInput(std::string stream, zmq::socket_t socket, RunShared& shared)
    : stream_(std::move(stream)), socket_(std::move(socket)), shared_(shared) {}

void NetworkInput::add_link(std::unique_ptr<Link> link, const std::string& node,
                            const std::string& port) {
  if (links_.empty()) {
    blame_node_ = node;
    where_ = "input '" + port + "' (stream '" + stream_ + "')";
  }
  links_.push_back(std::move(link));
}

void NetworkInput::refuse(const std::string& what) const {
  throw NodeFailure{blame_node_, where_ + ": " + what};
}

void NetworkInput::run() {
  try {
    bool ended = false;
    // A blocking receive with a timeout, not a poll and then a receive:
    // while messages are queued it returns them without a system call,
    // where each poll costs ZeroMQ two (its command mailbox, getpid).
    socket_.set(zmq::sockopt::rcvtimeo, static_cast<int>(kPollInterval.count()));
    zmq::message_t message;
    while (!ended) {
      if (shared_.abort) throw Aborted{};
      if (!socket_.recv(message, zmq::recv_flags::none)) continue;  // timed out
      handoff_acquire(message);
      if (message.more()) {
        take_checkpoint(message);  // a marker: [id, the receiver's position]
      } else {
        handle(message, ended);
      }
    }
  } catch (const Aborted&) {
  } catch (const NodeFailure& failure) {
    shared_.fail(failure.node, failure.what);
  } catch (const std::exception& e) {
    shared_.fail(blame_node_, where_ + ": " + e.what());
  }
}

void NetworkInput::take_part_in_checkpoints(CheckpointCoordinator& coordinator, std::size_t index) {
  checkpoints_ = &coordinator;
  checkpoint_index_ = index;
}

void NetworkInput::take_checkpoint(const zmq::message_t& id_frame) {
  zmq::message_t position;
  if (!socket_.recv(position, zmq::recv_flags::none) || id_frame.size() != sizeof(std::uint64_t)) {
    refuse("malformed checkpoint marker");
  }
  std::uint64_t id = 0;
  std::memcpy(&id, id_frame.data(), sizeof id);
  if (checkpoints_ == nullptr) return;
  StateBuffer state;
  state.value(next_sequence_);
  state.values(
      std::span<const std::byte>(static_cast<const std::byte*>(position.data()), position.size()));
  checkpoints_->deliver(checkpoint_index_, id, state.take());
  for (auto& link : links_) link->push_checkpoint(id);
}

std::vector<std::byte> NetworkInput::restore_state(std::span<const std::byte> bytes) {
  StateBytesReader state(bytes);
  next_sequence_ = state.value<std::uint64_t>();
  auto position = state.values<std::byte>();
  if (state.remaining() != 0) throw std::runtime_error("the saved state has trailing bytes");
  return position;
}

// A stream is finite where it enters a graph (NodeRunner blames a node
// whose output is not): a received NaN or infinity came from a sender that
// is not a driftflow graph, or one that is damaged, and is refused here,
// where it entered, as file_source refuses one in a record.
void NetworkInput::refuse_non_finite(std::span<const double> values, const BatchView& wire) const {
  const std::size_t at = first_non_finite(values);
  const double v = values[at];
  const std::size_t channels = wire.channels;
  refuse(std::string(std::isnan(v) ? "NaN"
                     : v > 0       ? "+inf"
                                   : "-inf") +
         " received at sample " + std::to_string(wire.first_index + at / channels) +
         (channels > 1
              ? " channel " + std::to_string(at % channels + 1) + " of " + std::to_string(channels)
              : std::string()) +
         ": a stream carries finite values only (the sending graph checks its own; this one "
         "came from a sender that is not a driftflow graph, or a damaged one)");
}

void NetworkInput::handle(const zmq::message_t& message, bool& ended) {
  if (const auto view = view_batch_envelope(message)) {
    const BatchView& wire = *view;
    OutputBatch batch = pool_->allocate(wire.samples(), wire.channels);
    wire.copy_values(batch.values().data());
    if (!all_finite(batch.values())) refuse_non_finite(batch.values(), wire);
    batch.set_sample_rate_hz(wire.sample_rate_hz);
    batch.set_unit(std::string(wire.unit));
    batch.set_label(std::string(wire.label));
    batch.set_first_index(wire.first_index);
    batch.set_first_timestamp_ns(wire.first_timestamp_ns);
    push_to_all(links_, batch.release(), next_sequence_++);
    return;
  }
  // Models, the end, and whatever the view leaves: protobuf decides.
  if (!decode_envelope(message, scratch_)) {
    refuse("undecodable message of " + std::to_string(message.size()) + " bytes");
  }
  const std::uint64_t sequence = next_sequence_++;
  switch (scratch_.body_case()) {
    case msg::Envelope::kBatch: {
      const auto& wire = scratch_.batch();
      refuse("malformed batch of " + std::to_string(wire.values_size()) + " values, " +
             std::to_string(wire.values_f32_size()) + " float32 values and " +
             std::to_string(wire.channels()) + " channels");
    }
    case msg::Envelope::kModel: {
      const auto model = std::make_shared<const msg::ModelUpdate>(scratch_.model());
      for (auto& link : links_) link->push_model(model, sequence);
      break;
    }
    case msg::Envelope::kEnd:
      // In reverse, as NodeRunner ends its outputs: the sinks that run on
      // this thread, listed first, learn of the end last.
      for (auto link = links_.rbegin(); link != links_.rend(); ++link) {
        (*link)->push_end(scratch_.end().samples(), sequence);
      }
      if (checkpoints_ != nullptr) checkpoints_->node_done(checkpoint_index_);
      ended = true;
      break;
    case msg::Envelope::BODY_NOT_SET:
      refuse("message without body");
  }
}

}  // namespace driftflow
