#pragma once
// The unit of every stream, known before anything runs: sources state it
// (a parameter, a fixed unit), filters pass their input's on or set their
// own (PortSpec::output_unit), network bindings may declare it. Each input
// is then checked against what its port accepts (PortSpec::accepts_units,
// same_unit_as, converts_to), so a record in LSB never reaches an Allan
// sink that reports in mg.
#include <string>
#include <vector>

#include "graph/graph_model.hpp"

namespace driftflow {

// Fills ResolvedStream::unit in topological order; one line per mismatch,
// "file:line:col: node 'allan': input 'raw' expects ... but stream 'raw'
// from source.out carries 'LSB'; set source.scale and source.unit".
std::vector<std::string> resolve_stream_units(ResolvedGraph& graph,
                                              const std::vector<SourceLocation>& network_where);

}  // namespace driftflow
