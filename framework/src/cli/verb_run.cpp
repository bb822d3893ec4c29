// driftflow run GRAPH: validate the whole graph, then run it.
#include <iostream>

#include "cli/graph_session.hpp"
#include "cli/verb.hpp"

namespace driftflow::cli {
namespace {

int run_verb(const std::vector<std::string>& args) {
  GraphOptions options;
  options.runs_here = true;
  auto loaded = load_graph_verb(
      args,
      "driftflow run GRAPH [--set NODE.PARAM=VALUE ...] [--out DIR] [--monitor HOST:PORT] "
      "[--checkpoint DIR [--checkpoint-every T] [--resume]] [--plugin-path DIR]",
      kWithSet | kWithOut | kWithMonitor | kWithCheckpoint, options);
  if (const int* code = std::get_if<int>(&loaded)) return *code;
  const ResolvedGraph* graph = &std::get<ResolvedGraph>(loaded);
  return run_prepared_graph(*graph, options);
}

const RegisterVerb registered{{"run", "validate and run a graph file", run_verb}};

}  // namespace
}  // namespace driftflow::cli
