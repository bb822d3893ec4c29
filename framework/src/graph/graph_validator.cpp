// Whole-graph validation: everything that can be known before a node runs
// is checked here, so a graph either starts correct or does not start.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <functional>
#include <optional>
#include <set>

#include "driftflow/params.hpp"
#include "driftflow/text.hpp"
#include "graph/graph_model.hpp"
#include "graph/stream_units.hpp"
#include "host/close_matches.hpp"
#include "net/security.hpp"
#include "net/stream_binding.hpp"

namespace driftflow {
namespace {

struct Problems {
  std::vector<std::string> lines;
  void add(const SourceLocation& where, const std::string& text) {
    lines.push_back(where.prefix() + text);
  }
};

std::string in_quotes(const std::string& s) { return "'" + s + "'"; }

// Node, stream and graph names become file names (csv_sink's default
// <node>.csv, the output folder out/<graph>) and parts of network and inproc
// endpoints: a '/' or ".." would write outside the output folder, a NUL
// would cut an endpoint short so that two streams share it.
std::optional<std::string> name_problem(const std::string& what, const std::string& name) {
  constexpr std::size_t kMaxName = 128;
  const bool allowed = std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  });
  if (allowed && name.size() <= kMaxName && name.front() != '.' && name.front() != '-') {
    return std::nullopt;
  }
  return what + " name '" + printable(name, Escaped::kNonAscii) +
         "' is not allowed: a name is letters, digits, '_', '-' and '.' (not first), at most " +
         std::to_string(kMaxName) + " characters (it names files and network endpoints)";
}

std::vector<const PortSpec*> ports_of(const PluginInfo& info, PortDirection direction) {
  std::vector<const PortSpec*> out;
  for (const auto& port : info.ports) {
    if (port.direction == direction) out.push_back(&port);
  }
  return out;
}

// "PORT:stream" or "stream" (only when the plugin has one port that way).
void bind_streams(const graph::Node& config, const PluginInfo& info, PortDirection direction,
                  const std::vector<SourceLocation>& where, std::map<std::string, std::string>& out,
                  Problems& problems) {
  const auto ports = ports_of(info, direction);
  const char* what = direction == PortDirection::kInput ? "input" : "output";
  const auto& entries =
      direction == PortDirection::kInput ? config.input_stream() : config.output_stream();
  for (int i = 0; i < entries.size(); ++i) {
    const std::string& entry = entries[i];
    const SourceLocation& at = where[static_cast<std::size_t>(i)];
    const std::string node = "node " + in_quotes(config.name()) + ": ";
    std::string port;
    std::string stream;
    if (const auto colon = entry.find(':'); colon != std::string::npos) {
      port = entry.substr(0, colon);
      stream = entry.substr(colon + 1);
    } else {
      stream = entry;
      if (ports.size() != 1) {
        std::string names;
        for (const auto* p : ports) names += (names.empty() ? "" : ", ") + p->name;
        problems.add(at, node + what + " stream " + in_quotes(entry) + " needs a port name (" +
                             "PORT:stream); plugin " + info.name + " has " + what +
                             " ports: " + (names.empty() ? "none" : names));
        continue;
      }
      port = ports.front()->name;
    }
    if (stream.empty()) {
      problems.add(at, node + what + " " + in_quotes(entry) + " names no stream");
      continue;
    }
    if (const auto problem = name_problem("stream", stream)) {
      problems.add(at, node + *problem);
      continue;
    }
    const bool known =
        std::any_of(ports.begin(), ports.end(), [&](const PortSpec* p) { return p->name == port; });
    if (!known) {
      std::vector<std::string> names;
      for (const auto* p : ports) names.push_back(p->name);
      problems.add(at, node + "plugin " + info.name + " has no " + what + " port " +
                           in_quotes(port) + did_you_mean(port, names));
      continue;
    }
    if (!out.emplace(port, stream).second) {
      problems.add(at, node + what + " port " + in_quotes(port) + " is wired twice");
    }
  }
}

void check_params(const graph::Node& config, const ParsedNode& parsed, const PluginInfo& info,
                  std::map<std::string, std::string>& out, Problems& problems) {
  const std::string node = "node " + in_quotes(config.name()) + ": ";
  const std::size_t before = problems.lines.size();
  std::vector<std::string> names;
  for (const auto& spec : info.params) names.push_back(spec.name);
  for (const auto& param : config.param()) {
    const SourceLocation& at =
        parsed.param_where.count(param.key()) ? parsed.param_where.at(param.key()) : parsed.where;
    const auto spec = std::find_if(info.params.begin(), info.params.end(),
                                   [&](const ParamSpec& s) { return s.name == param.key(); });
    if (spec == info.params.end()) {
      problems.add(at, node + "unknown parameter " + in_quotes(param.key()) + " for plugin " +
                           info.name + did_you_mean(param.key(), names));
      continue;
    }
    if (!out.emplace(param.key(), param.value()).second) {
      problems.add(at, node + "parameter " + in_quotes(param.key()) + " is given twice");
      continue;
    }
    if (auto why = check_param_value(*spec, param.value()); !why.empty()) {
      problems.add(at, node + "parameter " + in_quotes(param.key()) + " (" + to_string(spec->type) +
                           "): " + why);
    }
  }
  for (const auto& spec : info.params) {
    if (spec.required && !out.count(spec.name)) {
      problems.add(parsed.where, node + "required parameter " + in_quotes(spec.name) +
                                     " of plugin " + info.name + " is not given");
    } else if (spec.required && out.at(spec.name).empty()) {
      // `param { key: "path" }` without a value: refused here, with its
      // line, rather than by the node ("cannot open file ''").
      const SourceLocation& at =
          parsed.param_where.count(spec.name) ? parsed.param_where.at(spec.name) : parsed.where;
      problems.add(at, node + "required parameter " + in_quotes(spec.name) + " of plugin " +
                           info.name + " is given without a value");
    }
  }
  // The plugin's joint checks (a product of sizes, one bound that depends on
  // another parameter) once every value is valid on its own: what the node
  // would refuse when created, refused here with the node's line.
  if (info.check_params == nullptr || problems.lines.size() != before) return;
  try {
    const std::string why = info.check_params(Params(config.name(), info.params, out));
    if (!why.empty()) problems.add(parsed.where, node + why);
  } catch (const std::exception& e) {
    problems.add(parsed.where, node + e.what());
  }
}

void wire_streams(ResolvedGraph& graph, Problems& problems) {
  for (std::size_t n = 0; n < graph.nodes.size(); ++n) {
    const auto& node = graph.nodes[n];
    for (const auto& [port, stream] : node.outputs) {
      auto& s = graph.streams[stream];
      s.name = stream;
      if (s.producer) {
        const auto& other = graph.nodes[s.producer->node];
        problems.add(node.where, "stream " + in_quotes(stream) +
                                     " is produced by two outputs: " + other.name + "." +
                                     s.producer->port + " and " + node.name + "." + port);
        continue;
      }
      s.producer = PortRef{n, port};
      s.kind = find_port(node.plugin->info(), port, PortDirection::kOutput)->kind;
    }
  }
  for (int b = 0; b < graph.config.network_size(); ++b) {
    const auto& binding = graph.config.network(b);
    auto& s = graph.streams[binding.stream()];
    s.name = binding.stream();
    s.network_binding = b;
  }
  for (std::size_t n = 0; n < graph.nodes.size(); ++n) {
    const auto& node = graph.nodes[n];
    const auto& info = node.plugin->info();
    for (const auto& [port, stream] : node.inputs) {
      auto& s = graph.streams[stream];
      s.name = stream;
      s.consumers.push_back(PortRef{n, port});
      const auto kind = find_port(info, port, PortDirection::kInput)->kind;
      if (!s.producer) {
        if (!s.network_binding) {
          problems.add(node.where, "node " + in_quotes(node.name) + ": input " + in_quotes(port) +
                                       " reads stream " + in_quotes(stream) +
                                       ", which no node produces");
        } else {
          s.kind = kind;
        }
        continue;
      }
      if (s.kind != kind) {
        const auto& producer = graph.nodes[s.producer->node];
        problems.add(node.where, "node " + in_quotes(node.name) + ": input " + in_quotes(port) +
                                     " expects " + to_string(kind) + " but stream " +
                                     in_quotes(stream) + " from " + producer.name + "." +
                                     s.producer->port + " carries " + to_string(s.kind));
      }
    }
    for (const auto& port : info.ports) {
      if (port.direction == PortDirection::kInput && !port.optional &&
          !node.inputs.count(port.name)) {
        problems.add(node.where, "node " + in_quotes(node.name) + ": required input " +
                                     in_quotes(port.name) + " (" + to_string(port.kind) +
                                     ") is not connected");
      }
    }
  }
}

// Kahn's algorithm; the nodes left over lie on a cycle.
void order_nodes(ResolvedGraph& graph, Problems& problems) {
  const std::size_t count = graph.nodes.size();
  std::vector<std::set<std::size_t>> successors(count);
  std::vector<std::size_t> indegree(count, 0);
  for (const auto& [name, stream] : graph.streams) {
    if (!stream.producer) continue;
    for (const auto& consumer : stream.consumers) {
      if (successors[stream.producer->node].insert(consumer.node).second) ++indegree[consumer.node];
    }
  }
  std::vector<std::size_t> ready;
  for (std::size_t n = 0; n < count; ++n) {
    if (indegree[n] == 0) ready.push_back(n);
  }
  while (!ready.empty()) {
    const std::size_t n = ready.back();
    ready.pop_back();
    graph.topological_order.push_back(n);
    for (std::size_t next : successors[n]) {
      if (--indegree[next] == 0) ready.push_back(next);
    }
  }
  if (graph.topological_order.size() != count) {
    // Left over are the cycles and what lies downstream of them; peeling
    // the nodes no left-over node reads from leaves those on a cycle.
    std::vector<bool> left(count);
    std::vector<std::size_t> outdegree(count, 0);
    for (std::size_t n = 0; n < count; ++n) left[n] = indegree[n] > 0;
    for (std::size_t n = 0; n < count; ++n) {
      if (!left[n]) continue;
      for (std::size_t next : successors[n]) outdegree[n] += left[next] ? 1 : 0;
    }
    std::vector<std::size_t> sinks;
    for (std::size_t n = 0; n < count; ++n) {
      if (left[n] && outdegree[n] == 0) sinks.push_back(n);
    }
    while (!sinks.empty()) {
      const std::size_t n = sinks.back();
      sinks.pop_back();
      left[n] = false;
      for (std::size_t before = 0; before < count; ++before) {
        if (left[before] && successors[before].count(n) && --outdegree[before] == 0) {
          sinks.push_back(before);
        }
      }
    }
    std::string members;
    for (std::size_t n = 0; n < count; ++n) {
      if (left[n]) members += (members.empty() ? "" : ", ") + graph.nodes[n].name;
    }
    problems.add(SourceLocation{graph.file, 0, 0}, "graph has a cycle through nodes: " + members);
  }
}

// The key files of a secure binding, read as the run will read them: a
// file of the wrong kind, malformed, a folder or open to others is a
// problem here rather than when the links are made; one that does not
// exist on this host goes to `absent` (ResolvedGraph::absent_key_files):
// `run` refuses it, `validate` warns (a graph is often checked away from
// the host it runs on, and the shipped examples name keys that
// `driftflow keygen` makes).
void check_key_files(const net::StreamConfig& config, const SourceLocation& where,
                     Problems& problems, std::vector<std::string>& absent) {
  if (!config.secure()) return;
  auto check = [&](const std::string& file, const std::function<void()>& read) {
    std::error_code error;
    if (!std::filesystem::exists(file, error)) {
      const std::string line = where.prefix() + "network stream " + in_quotes(config.stream) +
                               ": key file " + file + " does not exist here";
      if (std::find(absent.begin(), absent.end(), line) == absent.end()) absent.push_back(line);
      return;
    }
    try {
      read();
    } catch (const std::exception& e) {
      problems.add(where, "network stream " + in_quotes(config.stream) + ": " + e.what());
    }
  };
  check(config.secret_key_file, [&] { (void)net::read_secret_key_file(config.secret_key_file); });
  for (const auto& file : config.trusted_key_files)
    check(file, [&] { (void)net::read_public_key_file(file); });
}

// Each network binding names a stream a node produces or reads, at most
// once, and resolves (endpoint, mode, backpressure, keys, ...) as it will
// when the links are made, so `validate` finds what `run` would.
void check_network(const ParsedGraph& parsed, ResolvedGraph& graph, Problems& problems) {
  std::set<std::string> bound;
  for (int i = 0; i < parsed.config.network_size(); ++i) {
    const auto& binding = parsed.config.network(i);
    const auto index = static_cast<std::size_t>(i);
    const SourceLocation where = index < parsed.network_where.size()
                                     ? parsed.network_where[index]
                                     : SourceLocation{parsed.file, 0, 0};
    const auto stream = graph.streams.find(binding.stream());
    if (stream == graph.streams.end() ||
        (!stream->second.producer && stream->second.consumers.empty())) {
      problems.add(where, "network binding of stream " + in_quotes(binding.stream()) +
                              ": no node produces or reads it");
      continue;
    }
    if (!bound.insert(binding.stream()).second) {
      problems.add(where, "stream " + in_quotes(binding.stream()) + " is bound twice");
      continue;
    }
    try {
      check_key_files(
          net::resolve_binding(binding, stream->second.producer.has_value(), graph.name), where,
          problems, graph.absent_key_files);
    } catch (const std::exception& e) {
      problems.add(where, e.what());
    }
  }
}

}  // namespace

const PortSpec* find_port(const PluginInfo& info, const std::string& name, PortDirection dir) {
  for (const auto& port : info.ports) {
    if (port.name == name && port.direction == dir) return &port;
  }
  return nullptr;
}

ResolvedGraph resolve_graph(const ParsedGraph& parsed, const Registry& registry) {
  ResolvedGraph graph;
  graph.config = parsed.config;
  graph.file = parsed.file;
  graph.from_file = parsed.from_file;
  graph.name = parsed.config.name().empty() ? "graph" : parsed.config.name();
  Problems problems;
  if (parsed.config.node_size() == 0) {
    problems.add(SourceLocation{parsed.file, 0, 0}, "graph has no nodes");
  }
  if (const auto problem = name_problem("graph", graph.name)) {
    problems.add(SourceLocation{parsed.file, 0, 0}, *problem);
  }
  std::set<std::string> names;
  std::vector<std::string> plugin_names;
  for (const auto& plugin : registry.all()) plugin_names.push_back(plugin->info().name);
  for (int i = 0; i < parsed.config.node_size(); ++i) {
    const auto& config = parsed.config.node(i);
    const auto& where = parsed.nodes[static_cast<std::size_t>(i)];
    if (config.name().empty()) {
      problems.add(where.where, "node without a name (plugin " + config.plugin() + ")");
      continue;
    }
    if (!names.insert(config.name()).second) {
      problems.add(where.where, "duplicate node name " + in_quotes(config.name()));
      continue;
    }
    if (const auto problem = name_problem("node", config.name())) {
      problems.add(where.where, *problem);
      continue;
    }
    auto plugin = registry.find(config.plugin());
    if (!plugin) {
      // A library named like the plugin that the registry refused says why.
      std::string refused;
      for (const auto& problem : registry.problems()) {
        if (problem.find("/" + config.plugin() + ".so:") != std::string::npos) {
          refused = "; its library was refused: " + problem;
        }
      }
      problems.add(where.where, "node " + in_quotes(config.name()) + ": unknown plugin " +
                                    in_quotes(config.plugin()) +
                                    did_you_mean(config.plugin(), plugin_names) +
                                    (refused.empty() ? " (see `driftflow plugins`)" : refused));
      continue;
    }
    ResolvedNode node;
    node.name = config.name();
    node.plugin = plugin;
    node.where = where.where;
    check_params(config, where, plugin->info(), node.params, problems);
    bind_streams(config, plugin->info(), PortDirection::kInput, where.input_where, node.inputs,
                 problems);
    bind_streams(config, plugin->info(), PortDirection::kOutput, where.output_where, node.outputs,
                 problems);
    graph.nodes.push_back(std::move(node));
  }
  if (problems.lines.empty()) {
    wire_streams(graph, problems);
    check_network(parsed, graph, problems);
    order_nodes(graph, problems);
  }
  // Units flow in topological order: only for a graph wired without cycles.
  if (problems.lines.empty()) {
    for (auto& line : resolve_stream_units(graph, parsed.network_where)) {
      problems.lines.push_back(std::move(line));
    }
  }
  if (!problems.lines.empty()) {
    std::string text;
    for (const auto& line : problems.lines) text += (text.empty() ? "" : "\n") + line;
    // A warning may say why a problem is one (a unit `G` refused where an
    // acceleration is expected: "did you mean 'g'?").
    for (const auto& line : graph.warnings) text += "\ndriftflow: warning: " + line;
    throw GraphError(text);
  }
  return graph;
}

}  // namespace driftflow
