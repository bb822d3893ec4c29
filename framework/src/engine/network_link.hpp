#pragma once
// Where a stream leaves the process: its batches are serialized here,
// once, into Envelopes for the network sender's thread (net/sender.hpp),
// which keeps them in its replay buffer and puts them on the wire.
#include <memory>
#include <string>
#include <zmq.hpp>

#include "engine/link.hpp"
#include "runtime/run_state.hpp"
#include "runtime/wire_buffers.hpp"

namespace driftflow {

class NetworkLink final : public Link {
 public:
  // `float32`: the stream is sent as float32, and each batch is checked to
  // hold only float32 values (a value that is not stops the producer).
  NetworkLink(zmq::socket_t socket, const RunShared& shared, std::string stream, bool float32)
      : socket_(std::move(socket)),
        shared_(shared),
        stream_(std::move(stream)),
        float32_(float32) {}
  void push_batch(BatchPtr&& batch, std::uint64_t sequence) override;
  void push_model(const ModelPtr& model, std::uint64_t sequence) override;
  void push_end(std::uint64_t samples, std::uint64_t sequence) override;
  // To the sender as two frames, [id, empty], after the messages the
  // checkpoint covers (net/sender_checkpoint.cpp).
  void push_checkpoint(std::uint64_t id) override;

 private:
  void send(zmq::message_t& envelope);
  zmq::socket_t socket_;
  const RunShared& shared_;
  std::string stream_;
  bool float32_;
  std::unique_ptr<WireBuffers, WireBuffersDeleter> buffers_{new WireBuffers};
};

}  // namespace driftflow
