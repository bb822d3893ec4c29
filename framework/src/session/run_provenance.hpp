#pragma once
// Where a run's results come from, for its run.json: this driftflow (version,
// source revision, compiler, build type), the graph (file, SHA-256, the
// resolved text after --set, the overrides as given), every node's plugin
// and library, every file the sources read (size, modification time,
// SHA-256) and every network stream (endpoint, peer id), and the host.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "graph/graph_model.hpp"

namespace driftflow {

// Reads and hashes the graph file and every input file; an input that
// cannot be read is listed with the reason instead of a hash (the run that
// follows reports it as its own error).
// `overrides` are the --set assignments as given.
nlohmann::json run_provenance(const ResolvedGraph& graph,
                              const std::vector<std::string>& overrides);

}  // namespace driftflow
