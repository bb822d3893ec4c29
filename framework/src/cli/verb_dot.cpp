// driftflow dot GRAPH: the wired graph as Graphviz text (pipe into `dot -Tsvg`).
#include <iostream>

#include "cli/graph_session.hpp"
#include "cli/quoted.hpp"
#include "cli/verb.hpp"

namespace driftflow::cli {
namespace {

// A Graphviz quoted string; a line break in the text becomes Graphviz's \n.
std::string dot_id(const std::string& text) { return quoted(text); }

int dot_verb(const std::vector<std::string>& args) {
  GraphOptions options;
  auto loaded = load_graph_verb(args, "driftflow dot GRAPH", 0, options);
  if (const int* code = std::get_if<int>(&loaded)) return *code;
  const ResolvedGraph* graph = &std::get<ResolvedGraph>(loaded);
  std::cout << "digraph " << dot_id(graph->name) << " {\n  rankdir=LR;\n  node [shape=box];\n";
  for (const auto& node : graph->nodes) {
    std::cout << "  " << dot_id(node.name)
              << " [label=" << dot_id(node.name + "\n(" + node.plugin->info().name + ")") << "];\n";
  }
  for (const auto& [name, stream] : graph->streams) {
    for (const auto& consumer : stream.consumers) {
      const std::string from =
          stream.producer ? dot_id(graph->nodes[stream.producer->node].name) : dot_id(name);
      if (!stream.producer) std::cout << "  " << from << " [shape=ellipse];\n";
      const std::string label = stream.producer
                                    ? stream.producer->port + " -> " + name + " -> " + consumer.port
                                    : name + " -> " + consumer.port;
      std::cout << "  " << from << " -> " << dot_id(graph->nodes[consumer.node].name)
                << " [label=" << dot_id(label)
                << (stream.kind == MessageKind::kModel ? ", style=dashed" : "") << "];\n";
    }
  }
  std::cout << "}\n";
  return kExitOk;
}

const RegisterVerb registered{{"dot", "print the wired graph as Graphviz text", dot_verb}};

}  // namespace
}  // namespace driftflow::cli
