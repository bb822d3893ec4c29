// Fuzz target: a graph file, as `driftflow run` reads it. Parsing, the
// "--set" overrides and whole-graph validation must end in a result or a
// GraphError; any other exception, crash or sanitizer report is a bug.
//
// Input: graph text. Lines "#set NODE.PARAM=VALUE" (comments to the
// parser) are also applied as overrides, as the CLI does with --set.
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "graph/graph_model.hpp"
#include "host/registry.hpp"

namespace {

const driftflow::Registry& registry() {
  // The plugins of this build tree (the default search path), loaded once.
  static const driftflow::Registry instance;
  return instance;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (registry().all().empty()) {
    // Without plugins only "unknown plugin" would ever be reached.
    std::abort();
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  driftflow::ParsedGraph parsed;
  try {
    parsed = driftflow::parse_graph_text(text, "fuzz.pbtxt");
  } catch (const driftflow::GraphError& e) {
    if (std::string(e.what()).rfind("fuzz.pbtxt", 0) != 0) std::abort();  // must name the file
    return 0;
  }
  if (parsed.nodes.size() != static_cast<std::size_t>(parsed.config.node_size())) std::abort();
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.rfind("#set ", 0) != 0) continue;
    try {
      driftflow::apply_override(parsed, line.substr(5));
    } catch (const driftflow::GraphError&) {
    }
  }
  try {
    const auto graph = driftflow::resolve_graph(parsed, registry());
    if (graph.topological_order.size() != graph.nodes.size()) std::abort();
  } catch (const driftflow::GraphError& e) {
    if (std::string(e.what()).empty()) std::abort();
  }
  return 0;
}
