#include "engine/engine.hpp"

#include <iostream>
#include <mutex>
#include <thread>
#include <zmq.hpp>

#include "engine/network_links.hpp"
#include "engine/node_runner.hpp"

namespace driftflow {
namespace {

std::string endpoint_of(const std::string& stream, const std::string& node,
                        const std::string& port) {
  return "inproc://driftflow/" + stream + "/" + node + "/" + port;
}

}  // namespace

RunResult run_graph(const ResolvedGraph& graph, const RunOptions& options) {
  RunShared shared;
  shared.log = options.log ? options.log : [](const std::string& line) {
    static std::mutex mutex;
    std::lock_guard lock(mutex);
    std::cerr << line << '\n';
  };
  shared.stop_signal = options.stop_signal;
  shared.output_dir = options.output_dir;

  zmq::context_t context;
  std::vector<std::unique_ptr<NodeRunner>> runners;
  // Nodes are built first, on this thread: a plugin that throws in its
  // constructor fails the run before any thread or socket exists.
  for (const auto& node : graph.nodes) {
    try {
      const auto& info = node.plugin->info();
      Params params(node.name, info.params, node.params);
      runners.push_back(std::make_unique<NodeRunner>(node, node.plugin->create(params), shared));
    } catch (const std::exception& e) {
      shared.fail(node.name, std::string("cannot create node: ") + e.what());
      return shared.result();
    }
  }
  // Consumers bind, producers connect; all on this thread before the node
  // threads start (thread start is the memory barrier ZeroMQ asks for when
  // a socket changes threads). Streams bound to an endpoint get a network
  // sender or receiver (network_links.hpp) as one more link.
  std::unique_ptr<NetworkLinks> network;
  try {
    network = std::make_unique<NetworkLinks>(context, shared, graph, options.high_water_mark);
    for (const auto& [name, stream] : graph.streams) {
      for (const auto& consumer : stream.consumers) {
        const auto& node = graph.nodes[consumer.node];
        zmq::socket_t pull(context, zmq::socket_type::pull);
        pull.set(zmq::sockopt::rcvhwm, options.high_water_mark);
        pull.set(zmq::sockopt::linger, 0);
        const std::string endpoint = endpoint_of(name, node.name, consumer.port);
        pull.bind(endpoint);
        runners[consumer.node]->add_input(consumer.port, name, stream.kind, std::move(pull));
        if (stream.producer) {
          zmq::socket_t push(context, zmq::socket_type::push);
          push.set(zmq::sockopt::sndhwm, options.high_water_mark);
          push.set(zmq::sockopt::sndtimeo, 100);
          push.set(zmq::sockopt::linger, 0);
          push.connect(endpoint);
          runners[stream.producer->node]->add_output_link(stream.producer->port, name,
                                                          std::move(push));
        } else if (stream.network_binding.has_value()) {
          network->add_consumer(name, endpoint);
        }
      }
      if (stream.producer && stream.network_binding.has_value()) {
        runners[stream.producer->node]->add_output_link(stream.producer->port, name,
                                                        network->producer_link(name));
      }
      if (stream.producer)
        runners[stream.producer->node]->declare_output(stream.producer->port, name);
    }
  } catch (const zmq::error_t& e) {
    shared.fail("(engine)", std::string("cannot create links: ") + e.what());
    return shared.result();
  } catch (const std::exception& e) {
    shared.fail("(network)", e.what());
    return shared.result();
  }

  network->start();
  std::vector<std::thread> threads;
  threads.reserve(runners.size());
  for (auto& runner : runners) threads.emplace_back([&runner] { runner->run(); });
  for (auto& thread : threads) thread.join();
  network->finish();
  runners.clear();  // nodes and sockets go before the context
  network.reset();
  return shared.result();
}

}  // namespace driftflow
