#pragma once
// What the engine sees of the network: for each stream bound to an
// endpoint, a sender (the stream has a producer here) or a receiver (it
// has none: it comes from the network). Built and connected on the engine
// thread before any node runs, so a bad endpoint or key fails the run
// early; started before the node threads, joined after them.
#include <memory>
#include <span>
#include <string>
#include <vector>
#include <zmq.hpp>

#include "graph/graph_model.hpp"
#include "runtime/run_state.hpp"
#include "runtime/stream_checkpoints.hpp"

namespace driftflow::net {
class NetworkSender;
class NetworkReceiver;
class ZapHandler;
}  // namespace driftflow::net

namespace driftflow {

class NetworkLinks {
 public:
  NetworkLinks(zmq::context_t& context, RunShared& shared, const ResolvedGraph& graph,
               int high_water_mark);
  ~NetworkLinks();

  bool empty() const;
  // Stream with a producer and a binding: the extra output link of the producer.
  zmq::socket_t producer_link(const std::string& stream);
  // The stream is sent as float32 (its binding's sample_format).
  bool sends_float32(const std::string& stream) const;
  // Stream without a producer: one more local consumer (inproc endpoint bound).
  void add_consumer(const std::string& stream, const std::string& endpoint);

  // Checkpoints: the receivers inject the run's markers (before start());
  // a resumed receiver starts from the position a checkpoint saved.
  // The senders take part as participants `first_sender`, `first_sender`
  // + 1, ... in the order of sent_streams().
  std::vector<std::string> sent_streams() const;
  void take_part_in_checkpoints(StreamCheckpoints& checkpoints, std::size_t first_sender);
  void restore_position(const std::string& stream, std::span<const std::byte> position);

  void start();
  // Joins the network threads, logs and writes <output>/network.json.
  void finish();

 private:
  zmq::context_t& context_;
  RunShared& shared_;
  int high_water_mark_;
  std::unique_ptr<net::ZapHandler> zap_;
  std::vector<std::unique_ptr<net::NetworkSender>> senders_;
  std::vector<std::unique_ptr<net::NetworkReceiver>> receivers_;
};

}  // namespace driftflow
