#include "session/graph_run.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <optional>

#include "engine/engine.hpp"
#include "results/run_folder.hpp"
#include "session/checkpoint_session.hpp"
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
  std::optional<CheckpointSession> checkpoints;
  if (options.checkpoint) {
    try {
      checkpoints.emplace(*options.checkpoint, graph, options.out_dir);
    } catch (const CheckpointRefused& e) {
      outcome.exit_code = 2;
      outcome.refused = e.what();
      return outcome;
    }
    if (checkpoints->already_published()) {
      // Killed after publishing, before DIR was told: nothing is left to run.
      try {
        checkpoints->published();
      } catch (const std::exception& e) {
        outcome.exit_code = 1;
        outcome.folder_error = "checkpoint: cannot mark the run finished: " + std::string(e.what());
        return outcome;
      }
      log("driftflow: run " + checkpoints->resumed_run() + " had published its results in " +
          options.out_dir.string() + " before it stopped; " + options.checkpoint->dir.string() +
          " now says it finished");
      return outcome;
    }
  }
  try {
    if (checkpoints && checkpoints->resuming()) {
      folder.emplace(options.out_dir, graph.name, log,
                     results::RunFolder::Resume{checkpoints->resumed_run()});
    } else {
      folder.emplace(options.out_dir, graph.name, log);
    }
  } catch (const std::exception& e) {
    if (!checkpoints || !checkpoints->resuming()) return folder_problem(e.what());
    outcome.exit_code = 2;
    outcome.refused = "cannot resume: " + std::string(e.what());
    return outcome;
  }
  auto provenance = run_provenance(graph, options.overrides);
  if (checkpoints) {
    provenance["checkpoint"] = {
        {"dir", options.checkpoint->dir.string()},
        {"every_s", std::chrono::duration<double>(options.checkpoint->every).count()},
        {"resumed_from", checkpoints->resumed_id()}};
    try {
      if (checkpoints->resuming()) {
        log("driftflow: resuming run " + checkpoints->resumed_run() + " from checkpoint " +
            std::to_string(checkpoints->resumed_id()) + " in " + options.checkpoint->dir.string());
      } else {
        checkpoints->started(folder->run_id());
      }
    } catch (const std::exception& e) {
      outcome.exit_code = 2;
      outcome.refused = "checkpoint: " + std::string(e.what());
      return outcome;
    }
  }
  folder->set_provenance(std::move(provenance));
  RunOptions run;
  run.output_dir = folder->staging();
  run.stop_signal = options.stop_signal;
  if (options.log) run.log = options.log;
  if (checkpoints) run.checkpoint = &checkpoints->plan();
  outcome.run = run_graph(graph, run);
  outcome.exit_code = outcome.run.exit_code;
  const bool has_checkpoint =
      checkpoints && (outcome.run.checkpoint_committed > 0 || checkpoints->resuming());
  // A replay stopped by a signal before its end, with a checkpoint to go on
  // from: kept for --resume rather than published as partial (a host that
  // shuts down sends SIGTERM before SIGKILL).
  if (has_checkpoint && outcome.exit_code > 128 && !outcome.run.partial.empty()) {
    folder->keep_for_resume();
    outcome.kept_for_resume = true;
    return outcome;
  }
  if (has_checkpoint) folder->keep_staging_on_failure();
  try {
    folder->finish(outcome.run);
  } catch (const std::exception& e) {
    outcome.exit_code = 1;
    outcome.folder_error = "output folder " + options.out_dir.string() + ": " + e.what();
  }
  // Published: the checkpoint says so, and a --resume is refused.
  if (checkpoints && outcome.exit_code != 1) {
    try {
      checkpoints->published();
    } catch (const std::exception& e) {
      outcome.exit_code = 1;
      outcome.folder_error = "checkpoint: cannot mark the run finished: " + std::string(e.what());
    }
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
