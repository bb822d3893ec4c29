#include "engine/engine.hpp"

#include <algorithm>
#include <functional>
#include <iostream>
#include <mutex>
#include <optional>
#include <thread>
#include <zmq.hpp>

#include "driftflow/run_thread.hpp"
#include "engine/network_input.hpp"
#include "engine/network_link.hpp"
#include "engine/network_links.hpp"
#include "engine/node_runner.hpp"
#include "net/protocol.hpp"
#include "runtime/malloc_policy.hpp"

namespace driftflow {
namespace {

PortIndex port_index(const ResolvedNode& node, const std::string& port, PortDirection direction) {
  if (const PortSpec* spec = find_port(node.plugin->info(), port, direction)) return spec->index;
  throw std::logic_error("node '" + node.name + "' has no port '" + port + "'");
}

// The worker plan. A node that reads exactly one stream runs on the thread
// of that stream's producer, called as the batch is emitted, so a chain of
// filters passes each batch through every kernel while it is in cache and
// a sole consumer may rewrite it in place. Threads of their own go to
// sources (they may block on a device), to streams that come from the
// network, and to nodes that read several streams (they wait for any).
bool runs_on_producer_thread(const NodeRunner& runner) { return runner.connected_inputs() == 1; }

// The order a stream's consumers get each batch: sinks that run on the
// producer's thread first. Such a sink is done with the batch when its
// call returns (unless it keeps it), so by the time the last consumer gets
// it, a filter there holds the only reference and may write in place
// instead of copying: a tap on a stream (a monitor, a counter) then costs
// the chain no copy.
std::vector<PortRef> delivery_order(const ResolvedGraph& graph, const ResolvedStream& stream,
                                    const std::vector<std::unique_ptr<NodeRunner>>& runners) {
  std::vector<PortRef> order = stream.consumers;
  std::stable_partition(order.begin(), order.end(), [&](const PortRef& consumer) {
    return graph.nodes[consumer.node].plugin->info().role() == NodeRole::kSink &&
           runs_on_producer_thread(*runners[consumer.node]);
  });
  return order;
}

// Streams from the network take part after the nodes, under a name no
// node can have.
std::string network_participant(const std::string& stream) { return "(network) " + stream; }

// The state a checkpoint holds for participant `name`, or a failure named
// after `node` when it holds none or a plugin of another version saved it.
const checkpoint::NodeState* saved_state(const checkpoint::Snapshot& snapshot,
                                         const CheckpointCoordinator::NodeIdentity& wanted,
                                         const std::string& node, RunShared& shared) {
  const auto saved = std::find_if(snapshot.nodes.begin(), snapshot.nodes.end(),
                                  [&](const auto& n) { return n.name == wanted.name; });
  if (saved == snapshot.nodes.end()) {
    shared.fail(node, "the checkpoint holds no state for this node");
    return nullptr;
  }
  if (saved->plugin != wanted.plugin || saved->version != wanted.version) {
    shared.fail(node, "the checkpoint was saved by plugin '" + saved->plugin + "' " +
                          saved->version + ", this run has '" + wanted.plugin + "' " +
                          wanted.version + ": its state cannot be restored");
    return nullptr;
  }
  return &*saved;
}

// Every node takes part (a node that cannot save its state is refused,
// named), restored first when resuming. False when the run cannot start.
bool take_part_in_checkpoints(const ResolvedGraph& graph, CheckpointPlan& plan,
                              const std::vector<std::unique_ptr<NodeRunner>>& runners,
                              const std::vector<std::unique_ptr<NetworkInput>>& network_inputs,
                              NetworkLinks& network, RunShared& shared,
                              std::optional<CheckpointCoordinator>& coordinator) {
  std::vector<CheckpointCoordinator::NodeIdentity> identities;
  for (std::size_t k = 0; k < runners.size(); ++k) {
    const auto& node = graph.nodes[k];
    const auto& info = node.plugin->info();
    if (!runners[k]->can_checkpoint()) {
      shared.fail(node.name, "cannot take part in checkpoints: plugin '" + info.name + "' " +
                                 info.version + " cannot save its state, or not as configured " +
                                 "(file_source reading a pipe, say); run without --checkpoint, " +
                                 "or leave this node out");
      return false;
    }
    identities.push_back({node.name, info.name, info.version});
  }
  // Then the streams: each received one (its NetworkInput's numbering and
  // its receiver's position), each sent one (its sender's position).
  const std::string protocol = "protocol " + std::to_string(net::kProtocolMajor);
  for (const auto& input : network_inputs) {
    identities.push_back({network_participant(input->stream()), "network receiver", protocol});
  }
  const std::size_t first_sender = identities.size();
  const auto sent = network.sent_streams();
  for (const auto& stream : sent) {
    identities.push_back({network_participant(stream), "network sender", protocol});
  }
  coordinator.emplace(plan, identities, shared);
  // Before a restore: a receiver forgets its state file's position here.
  network.take_part_in_checkpoints(*coordinator, first_sender);
  if (plan.resume_from) {
    // Restores participant k with `restore`, or fails the run naming it.
    auto restored = [&](std::size_t k, const std::string& blame, const char* what,
                        const std::function<void(std::span<const std::byte>)>& restore) {
      const auto* saved = saved_state(*plan.resume_from, identities[k], blame, shared);
      if (saved == nullptr) return false;
      try {
        restore(saved->state);
        return true;
      } catch (const std::exception& e) {
        shared.fail(blame,
                    std::string("cannot restore ") + what + " from the checkpoint: " + e.what());
        return false;
      }
    };
    for (std::size_t k = 0; k < runners.size(); ++k) {
      if (!restored(k, graph.nodes[k].name, "its state",
                    [&](auto bytes) { runners[k]->restore_state(bytes); })) {
        return false;
      }
    }
    for (std::size_t k = 0; k < network_inputs.size(); ++k) {
      auto& input = *network_inputs[k];
      if (!restored(runners.size() + k, identities[runners.size() + k].name,
                    "the stream's position", [&](auto bytes) {
                      network.restore_position(input.stream(), input.restore_state(bytes));
                    })) {
        return false;
      }
    }
    for (std::size_t k = 0; k < sent.size(); ++k) {
      if (!restored(first_sender + k, identities[first_sender + k].name, "the stream's position",
                    [&](auto bytes) { network.restore_position(sent[k], bytes); })) {
        return false;
      }
    }
  }
  plan.resume_from.reset();
  for (std::size_t k = 0; k < runners.size(); ++k) {
    runners[k]->take_part_in_checkpoints(*coordinator, k);
  }
  for (std::size_t k = 0; k < network_inputs.size(); ++k) {
    network_inputs[k]->take_part_in_checkpoints(*coordinator, runners.size() + k);
  }
  return true;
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
  std::unique_ptr<NetworkLinks> network;
  std::vector<std::unique_ptr<NetworkInput>> network_inputs;
  try {
    for (const auto& [name, stream] : graph.streams) {
      for (const auto& consumer : stream.consumers) {
        const auto& node = graph.nodes[consumer.node];
        runners[consumer.node]->add_input(port_index(node, consumer.port, PortDirection::kInput),
                                          name, stream);
      }
    }
    for (auto& runner : runners) {
      if (!runner->is_source() && !runs_on_producer_thread(*runner)) {
        runner->make_queues(options.queue_bytes);
      }
    }
    // Sockets are created on this thread before the workers start (thread
    // start is the memory barrier ZeroMQ asks for when a socket changes
    // threads).
    network = std::make_unique<NetworkLinks>(context, shared, graph, options.high_water_mark);
    if (!network->empty()) keep_freed_memory_for_reuse();
    for (const auto& [name, stream] : graph.streams) {
      NetworkInput* from_network = nullptr;
      if (!stream.producer && stream.network_binding) {
        zmq::socket_t pull(context, zmq::socket_type::pull);
        pull.set(zmq::sockopt::rcvhwm, options.high_water_mark);
        pull.set(zmq::sockopt::linger, 0);
        const std::string endpoint = "inproc://driftflow/net-in/" + name;
        pull.bind(endpoint);
        network->add_consumer(name, endpoint);
        network_inputs.push_back(std::make_unique<NetworkInput>(name, std::move(pull), shared));
        from_network = network_inputs.back().get();
      }
      for (const auto& consumer : delivery_order(graph, stream, runners)) {
        const auto& node = graph.nodes[consumer.node];
        NodeRunner& to = *runners[consumer.node];
        const PortIndex port = port_index(node, consumer.port, PortDirection::kInput);
        std::unique_ptr<Link> link;
        if (to.queues() != nullptr) {
          link = std::make_unique<QueueLink>(*to.queues(), port);
        } else {
          link = std::make_unique<DirectLink>(to, port);
        }
        if (from_network != nullptr) {
          from_network->add_link(std::move(link), node.name, consumer.port);
        } else if (stream.producer) {
          const auto& producer = graph.nodes[stream.producer->node];
          runners[stream.producer->node]->add_link(
              port_index(producer, stream.producer->port, PortDirection::kOutput), name,
              std::move(link));
        }
      }
      if (stream.producer) {
        const auto& producer = graph.nodes[stream.producer->node];
        const PortIndex port = port_index(producer, stream.producer->port, PortDirection::kOutput);
        if (stream.network_binding) {
          runners[stream.producer->node]->add_link(
              port, name,
              std::make_unique<NetworkLink>(network->producer_link(name), shared, name,
                                            network->sends_float32(name)));
        }
        runners[stream.producer->node]->declare_output(port, name);
      }
    }
  } catch (const zmq::error_t& e) {
    shared.fail("(engine)", std::string("cannot create links: ") + e.what());
    return shared.result();
  } catch (const std::exception& e) {
    shared.fail("(network)", e.what());
    return shared.result();
  }

  std::optional<CheckpointCoordinator> checkpoints;
  if (options.checkpoint != nullptr &&
      !take_part_in_checkpoints(graph, *options.checkpoint, runners, network_inputs, *network,
                                shared, checkpoints)) {
    return shared.result();
  }

  std::vector<std::thread> workers;
  {
    // Stop signals go to this thread, which only waits (driftflow/run_thread.hpp).
    const StopSignalsBlocked blocked;
    network->start();
    for (auto& runner : runners) {
      if (runner->is_source()) {
        workers.emplace_back([&runner] { runner->run_source(); });
      } else if (runner->queues() != nullptr) {
        workers.emplace_back([&runner] { runner->run_queued(); });
      }
    }
    for (auto& input : network_inputs) workers.emplace_back([&input] { input->run(); });
  }
  const std::size_t threads = workers.size();
  for (auto& worker : workers) worker.join();
  network->finish();
  // Nodes first (they may hold batches of any pool), then the runners and
  // network inputs, then the sockets, the pools last of all, then the
  // context.
  std::vector<std::unique_ptr<BatchPool>> pools;
  for (auto& runner : runners) {
    runner->destroy_node();
    runner->release_pools(pools);
  }
  for (auto& input : network_inputs) pools.push_back(input->release_pool());
  runners.clear();
  network_inputs.clear();
  network.reset();
  pools.clear();
  RunResult result = shared.result();
  result.threads = threads;
  if (checkpoints) result.checkpoint_committed = checkpoints->committed();
  return result;
}

}  // namespace driftflow
