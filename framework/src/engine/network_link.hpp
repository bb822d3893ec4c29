#pragma once
// Where a stream leaves the process: its batches are serialized here,
// once, into Envelopes for the network sender's thread (net/sender.hpp),
// which keeps them in its replay buffer and puts them on the wire.
#include <zmq.hpp>

#include "engine/link.hpp"
#include "runtime/run_state.hpp"

namespace driftflow {

class NetworkLink final : public Link {
 public:
  NetworkLink(zmq::socket_t socket, const RunShared& shared)
      : socket_(std::move(socket)), shared_(shared) {}
  void push_batch(BatchPtr&& batch, std::uint64_t sequence) override;
  void push_model(const ModelPtr& model, std::uint64_t sequence) override;
  void push_end(std::uint64_t samples, std::uint64_t sequence) override;

 private:
  void send(zmq::message_t& envelope);
  zmq::socket_t socket_;
  const RunShared& shared_;
};

}  // namespace driftflow
