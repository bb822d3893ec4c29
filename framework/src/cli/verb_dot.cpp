// driftflow dot GRAPH: the wired graph as Graphviz text (pipe into `dot -Tsvg`).
#include <iostream>

#include "cli/graph_session.hpp"
#include "cli/verb.hpp"
#include "session/graph_run.hpp"

namespace driftflow::cli {
namespace {

int dot_verb(const std::vector<std::string>& args) {
  GraphOptions options;
  auto loaded = load_graph_verb(args, "driftflow dot GRAPH", 0, options);
  if (const int* code = std::get_if<int>(&loaded)) return *code;
  const ResolvedGraph* graph = &std::get<ResolvedGraph>(loaded);
  std::cout << graph_dot(*graph);
  return kExitOk;
}

const RegisterVerb registered{{"dot", "print the wired graph as Graphviz text", dot_verb}};

}  // namespace
}  // namespace driftflow::cli
