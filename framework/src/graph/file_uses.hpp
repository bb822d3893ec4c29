#pragma once
// The files a graph's nodes read and write, by the parameters that declare
// them (ParamSpec::file): two nodes that would write one file (the second
// silently replaces the first's result), or a node that would write a file
// the graph reads (the record is lost while it is being replayed), and a
// relative name that leaves the output folder or takes a name publishing
// keeps for itself (run.json, failed-run/).
#include <filesystem>
#include <string>
#include <vector>

#include "graph/graph_model.hpp"

namespace driftflow {

// One line per conflict, "file:line:col: node 'b': ...", with written paths
// relative to `output_dir` and read ones to the working folder; empty when
// there is none.
std::vector<std::string> file_use_conflicts(const ResolvedGraph& graph,
                                            const std::filesystem::path& output_dir);

}  // namespace driftflow
