#include "in_process_graph.hpp"

namespace driftflow::testing {

Registry test_registry() { return Registry({TEST_PLUGIN_DIR}); }

RunResult run_text(const std::string& graph_text, const std::filesystem::path& out_dir) {
  const Registry registry = test_registry();
  const ResolvedGraph graph = resolve_graph(parse_graph_text(graph_text, "test.pbtxt"), registry);
  RunOptions options;
  options.output_dir = out_dir;
  options.log = [](const std::string&) {};
  return run_graph(graph, options);
}

}  // namespace driftflow::testing
