#include "graph/attach_monitor.hpp"

#include <unistd.h>

#include <atomic>
#include <set>

namespace driftflow {
namespace {

void add_param(graph::Node& node, const std::string& key, const std::string& value) {
  auto* param = node.add_param();
  param->set_key(key);
  param->set_value(value);
}

}  // namespace

void attach_monitor(ParsedGraph& parsed, const ResolvedGraph& resolved, const std::string& listen,
                    const std::map<std::string, std::string>& params) {
  // The nodes of this run share one page, and no other run's: two graphs
  // of one process (Python) never mix their streams on one page.
  static std::atomic<unsigned> runs{0};
  const std::string page =
      resolved.name + "-" + std::to_string(::getpid()) + "-" + std::to_string(++runs);
  std::set<std::string> taken;
  for (const auto& node : resolved.nodes) taken.insert(node.name);
  for (const auto& [name, stream] : resolved.streams) {
    std::string node_name = "monitor_" + name;
    for (int k = 2; taken.count(node_name) > 0; ++k) {
      node_name = "monitor_" + name + "_" + std::to_string(k);
    }
    taken.insert(node_name);
    graph::Node& node = *parsed.config.add_node();
    node.set_name(node_name);
    node.set_plugin("monitor");
    const bool model = stream.kind == MessageKind::kModel;
    node.add_input_stream((model ? "model0:" : "in0:") + name);
    add_param(node, "listen", listen);
    add_param(node, "graph", resolved.name);
    add_param(node, "page", page);
    add_param(node, model ? "model_streams" : "streams", name);
    // A bound stream without a producer in this graph is received.
    if (stream.network_binding && !stream.producer) add_param(node, "network_streams", name);
    for (const auto& [key, value] : params) add_param(node, key, value);
    ParsedNode where;
    where.where.file = "--monitor";
    where.input_where.assign(1, where.where);
    for (const auto& [key, value] : params) where.param_where[key] = where.where;
    parsed.nodes.push_back(std::move(where));
  }
}

}  // namespace driftflow
