#pragma once
// A graph as the engine runs it: parsed from a .pbtxt file (with the source
// location of every node, parameter and stream, for error messages), then
// resolved against the registry and validated as a whole.
#include <cstddef>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "driftflow/graph.pb.h"
#include "host/registry.hpp"

namespace driftflow {

// A graph that cannot run as written: syntax, wiring, parameters. The CLI
// exits with code 2 for these.
struct GraphError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct SourceLocation {
  std::string file;
  int line = 0;  // 1-based; 0 when unknown (e.g. built in code)
  int column = 0;
  std::string prefix() const;  // "file:line:col: " or "file: "
};

struct ParsedNode {
  SourceLocation where;
  std::map<std::string, SourceLocation> param_where;  // by key
  std::vector<SourceLocation> input_where;
  std::vector<SourceLocation> output_where;
};

struct ParsedGraph {
  graph::Graph config;
  std::string file;
  std::vector<ParsedNode> nodes;              // parallel to config.node()
  std::vector<SourceLocation> network_where;  // parallel to config.network()
  SourceLocation checkpoint_where;            // of the checkpoint block, when there is one
  bool from_file = false;                     // read from `file`; else text or nodes a program gave
};

// Throws GraphError "file:line:column: message" on a syntax error.
ParsedGraph parse_graph_file(const std::string& path);
ParsedGraph parse_graph_text(const std::string& text, const std::string& display_name);

// Applies "NODE.PARAM=VALUE" and "network.STREAM.FIELD=VALUE" overrides
// (from --set); an unknown node, stream or field is a GraphError.
// Values are checked later, with the rest of the graph.
void apply_override(ParsedGraph& graph, const std::string& assignment);

struct PortRef {
  std::size_t node = 0;
  std::string port;
};

struct ResolvedNode {
  std::string name;
  std::shared_ptr<const LoadedPlugin> plugin;
  std::map<std::string, std::string> params;   // given values only
  std::map<std::string, std::string> inputs;   // port -> stream
  std::map<std::string, std::string> outputs;  // port -> stream
  SourceLocation where;
};

struct ResolvedStream {
  std::string name;
  MessageKind kind = MessageKind::kBatch;
  std::optional<PortRef> producer;
  std::vector<PortRef> consumers;
  // Index into ResolvedGraph::config.network() when bound to an endpoint (an
  // index, not a pointer: the graph is copied and moved).
  std::optional<int> network_binding;
  // The unit its messages carry when validation knows it ("" for none;
  // empty optional when only the first batch will tell), and what a user
  // changes to change it ("set source.scale and source.unit").
  std::optional<std::string> unit;
  std::string unit_hint;
};

struct ResolvedGraph {
  std::string name;
  std::string file;
  bool from_file = false;  // ParsedGraph::from_file
  std::vector<ResolvedNode> nodes;
  std::map<std::string, ResolvedStream> streams;
  std::vector<std::size_t> topological_order;
  graph::Graph config;
  // What validation found that does not stop the run, "file:line:col: ..."
  // (a unit outside docs/units.md's table): the command line prints them.
  std::vector<std::string> warnings;
  // Key files a secure binding names that do not exist on this host,
  // "file:line:col: ...": a warning where the graph is only checked (it is
  // often checked away from the host it runs on), a problem where it runs.
  std::vector<std::string> absent_key_files;
};

// The port of that name and direction the plugin declares; nullptr when none.
const PortSpec* find_port(const PluginInfo& info, const std::string& name, PortDirection direction);

// Validates the whole graph before anything runs; throws GraphError with one
// line per problem found (the first line is the most important one).
ResolvedGraph resolve_graph(const ParsedGraph& parsed, const Registry& registry);

}  // namespace driftflow
