#pragma once
// `driftflow run GRAPH --monitor HOST:PORT`: a monitor node reading every
// stream of a validated graph, added without editing the graph file.
#include <map>
#include <string>

#include "graph/graph_model.hpp"

namespace driftflow {

// Adds to `parsed` (the graph `resolved` came from) one node of the
// monitor plugin per sample stream and per model stream of `resolved`,
// all served on `listen` (they share one page), each with `params` too
// (from `--set monitor.KEY=VALUE`); validate the result again. One node
// per stream, not one node with every stream: a node with one input runs
// on its producer's thread, so watching a stream adds no hand-over
// between threads to the graph.
void attach_monitor(ParsedGraph& parsed, const ResolvedGraph& resolved, const std::string& listen,
                    const std::map<std::string, std::string>& params = {});

}  // namespace driftflow
