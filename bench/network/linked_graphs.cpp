#include "linked_graphs.hpp"

#include <condition_variable>
#include <mutex>
#include <thread>

#include "graph/graph_model.hpp"
#include "host/registry.hpp"

namespace benchnet {

using namespace driftflow;

LinkedRun run_linked(const std::string& bound_graph, const std::filesystem::path& bound_out,
                     const std::string& connected_graph,
                     const std::filesystem::path& connected_out) {
  static Registry registry;
  const auto first = resolve_graph(parse_graph_text(bound_graph, "bound"), registry);
  std::mutex mutex;
  std::condition_variable bound;
  std::string endpoint;
  RunOptions first_options;
  first_options.output_dir = bound_out;
  first_options.log = [&](const std::string& line) {
    const auto at = line.find("bound at ");
    if (at == std::string::npos) return;
    std::lock_guard lock(mutex);
    endpoint = line.substr(at + 9);
    bound.notify_all();
  };
  LinkedRun run;
  bool first_done = false;
  std::thread first_thread([&] {
    run.bound = run_graph(first, first_options);
    std::lock_guard lock(mutex);
    first_done = true;
    bound.notify_all();
  });
  {
    std::unique_lock lock(mutex);
    bound.wait(lock, [&] { return !endpoint.empty() || first_done; });
    if (endpoint.empty()) {  // failed before it bound
      lock.unlock();
      first_thread.join();
      run.connected.exit_code = 1;
      return run;
    }
  }
  std::string text = connected_graph;
  text.replace(text.find("ENDPOINT"), 8, endpoint);
  RunOptions second_options;
  second_options.output_dir = connected_out;
  second_options.log = [](const std::string&) {};
  run.connected =
      run_graph(resolve_graph(parse_graph_text(text, "connected"), registry), second_options);
  first_thread.join();
  return run;
}

}  // namespace benchnet
