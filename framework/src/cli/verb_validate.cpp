// driftflow validate GRAPH: every check `run` does before starting, nothing more.
#include <iostream>

#include "cli/graph_session.hpp"
#include "cli/verb.hpp"

namespace driftflow::cli {
namespace {

int validate_verb(const std::vector<std::string>& args) {
  GraphOptions options;
  auto loaded = load_graph_verb(args, "driftflow validate GRAPH [--set NODE.PARAM=VALUE ...]",
                                kWithSet, options);
  if (const int* code = std::get_if<int>(&loaded)) return *code;
  const ResolvedGraph* graph = &std::get<ResolvedGraph>(loaded);
  std::size_t edges = 0;
  for (const auto& [name, stream] : graph->streams) edges += stream.consumers.size();
  std::cout << graph->file << ": ok (graph '" << graph->name << "', " << graph->nodes.size()
            << " nodes, " << graph->streams.size() << " streams, " << edges << " links)\n";
  return kExitOk;
}

const RegisterVerb registered{{"validate", "check a graph file without running it", validate_verb}};

}  // namespace
}  // namespace driftflow::cli
