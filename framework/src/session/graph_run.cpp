#include "session/graph_run.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <optional>

#include "engine/engine.hpp"
#include "results/run_folder.hpp"
#include "session/quoted.hpp"
#include "session/run_provenance.hpp"

namespace driftflow {
namespace {

// Made and tried before any node starts, so a bad output folder costs no
// work: nullopt when a file can be created in it.
std::optional<std::string> unusable_output_folder(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return "cannot create it: " + ec.message();
  const auto probe = dir / ".driftflow-write-test";
  if (std::FILE* file = std::fopen(probe.c_str(), "wb")) {
    std::fclose(file);
    std::filesystem::remove(probe, ec);
    return std::nullopt;
  }
  return std::string("cannot write in it: ") + std::strerror(errno);
}

// A Graphviz quoted string; a line break in the text becomes Graphviz's \n.
std::string dot_id(const std::string& text) { return quoted(text); }

}  // namespace

GraphRunOutcome run_and_publish(const ResolvedGraph& graph, const GraphRunOptions& options) {
  GraphRunOutcome outcome;
  const auto folder_problem = [&](const std::string& what) {
    outcome.exit_code = 2;
    outcome.output_folder_problem = true;
    outcome.folder_error = "output folder " + options.out_dir.string() + ": " + what;
    return outcome;
  };
  if (const auto problem = unusable_output_folder(options.out_dir)) return folder_problem(*problem);
  const auto log = options.log ? options.log
                               : std::function<void(const std::string&)>(
                                     [](const std::string& line) { std::cerr << line << '\n'; });
  std::optional<results::RunFolder> folder;
  try {
    folder.emplace(options.out_dir, graph.name, log);
  } catch (const std::exception& e) {
    return folder_problem(e.what());
  }
  folder->set_provenance(run_provenance(graph, options.overrides));
  RunOptions run;
  run.output_dir = folder->staging();
  run.stop_signal = options.stop_signal;
  if (options.log) run.log = options.log;
  outcome.run = run_graph(graph, run);
  outcome.exit_code = outcome.run.exit_code;
  try {
    folder->finish(outcome.run);
  } catch (const std::exception& e) {
    outcome.exit_code = 1;
    outcome.folder_error = "output folder " + options.out_dir.string() + ": " + e.what();
  }
  return outcome;
}

std::string graph_dot(const ResolvedGraph& graph) {
  std::string out = "digraph " + dot_id(graph.name) + " {\n  rankdir=LR;\n  node [shape=box];\n";
  for (const auto& node : graph.nodes) {
    out += "  " + dot_id(node.name) +
           " [label=" + dot_id(node.name + "\n(" + node.plugin->info().name + ")") + "];\n";
  }
  for (const auto& [name, stream] : graph.streams) {
    for (const auto& consumer : stream.consumers) {
      const std::string from =
          stream.producer ? dot_id(graph.nodes[stream.producer->node].name) : dot_id(name);
      if (!stream.producer) out += "  " + from + " [shape=ellipse];\n";
      const std::string label = stream.producer
                                    ? stream.producer->port + " -> " + name + " -> " + consumer.port
                                    : name + " -> " + consumer.port;
      out += "  " + from + " -> " + dot_id(graph.nodes[consumer.node].name) +
             " [label=" + dot_id(label) +
             (stream.kind == MessageKind::kModel ? ", style=dashed" : "") + "];\n";
    }
  }
  return out + "}\n";
}

}  // namespace driftflow
