#include "session/graph_run.hpp"

#include <google/protobuf/text_format.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <optional>

#include "checkpoint/snapshot_file.hpp"
#include "engine/engine.hpp"
#include "results/run_folder.hpp"
#include "results/sha256.hpp"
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

// What a checkpoint belongs to: the graph as resolved (its parameters,
// --set overrides applied), so a checkpoint of other parameters is refused.
std::string graph_sha256(const ResolvedGraph& graph) {
  std::string text;
  google::protobuf::TextFormat::PrintToString(graph.config, &text);
  return results::sha256_of_text(text);
}

// The checkpoint a run with --checkpoint starts from (nullopt: from the
// beginning); throws std::runtime_error with what the user must do when
// DIR does not fit the request.
std::optional<checkpoint::Snapshot> checkpoint_to_resume(const CheckpointRequest& request,
                                                         const std::string& graph_hash,
                                                         const std::filesystem::path& out_dir) {
  const std::string dir = request.dir.string();
  auto existing = checkpoint::read_snapshot(request.dir);
  if (!request.resume) {
    if (existing && !existing->finished) {
      throw std::runtime_error(dir + " holds checkpoint " + std::to_string(existing->id) +
                               " of run " + existing->run_id +
                               ", which did not finish: continue it with --resume, or remove " +
                               dir + " to start over");
    }
    return std::nullopt;
  }
  if (!existing) {
    throw std::runtime_error(dir +
                             " holds no committed checkpoint, so there is nothing to resume " +
                             "(run without --resume to start from the beginning)");
  }
  if (existing->finished) {
    throw std::runtime_error("the run of " + dir + " (" + existing->run_id +
                             ") finished and published its results in " + out_dir.string() +
                             ": nothing to resume");
  }
  if (existing->graph_sha256 != graph_hash) {
    throw std::runtime_error(dir + " is a checkpoint of another graph or other parameters " +
                             "(its graph's SHA-256 " + existing->graph_sha256 + ", this one's " +
                             graph_hash + "): it cannot be resumed with this graph");
  }
  return existing;
}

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
  CheckpointPlan plan;
  if (options.checkpoint) {
    const auto refuse = [&](const std::string& why) {
      outcome.exit_code = 2;
      outcome.refused = why;
      return outcome;
    };
    for (const auto& [name, stream] : graph.streams) {
      if (stream.network_binding) {
        return refuse("stream '" + name + "' is a network stream: checkpoints cover graphs " +
                      "without network streams for now (docs/checkpoint.md)");
      }
    }
    plan.dir = options.checkpoint->dir;
    plan.interval = options.checkpoint->every;
    plan.graph_sha256 = graph_sha256(graph);
    try {
      plan.resume_from =
          checkpoint_to_resume(*options.checkpoint, plan.graph_sha256, options.out_dir);
    } catch (const std::exception& e) {
      return refuse(e.what());
    }
  }
  try {
    if (plan.resume_from) {
      folder.emplace(options.out_dir, graph.name, log,
                     results::RunFolder::Resume{plan.resume_from->run_id});
    } else {
      folder.emplace(options.out_dir, graph.name, log);
    }
  } catch (const std::exception& e) {
    if (!plan.resume_from) return folder_problem(e.what());
    outcome.exit_code = 2;
    outcome.refused = "cannot resume: " + std::string(e.what());
    return outcome;
  }
  auto provenance = run_provenance(graph, options.overrides);
  if (options.checkpoint) {
    folder->keep_staging_on_failure();
    plan.run_id = folder->run_id();
    provenance["checkpoint"] = {
        {"dir", options.checkpoint->dir.string()},
        {"every_s", std::chrono::duration<double>(options.checkpoint->every).count()},
        {"resumed_from", plan.resume_from ? plan.resume_from->id : 0}};
    if (plan.resume_from) {
      log("driftflow: resuming run " + plan.run_id + " from checkpoint " +
          std::to_string(plan.resume_from->id) + " in " + plan.dir.string());
    }
  }
  folder->set_provenance(std::move(provenance));
  RunOptions run;
  run.output_dir = folder->staging();
  run.stop_signal = options.stop_signal;
  if (options.log) run.log = options.log;
  if (options.checkpoint) run.checkpoint = &plan;
  outcome.run = run_graph(graph, run);
  outcome.exit_code = outcome.run.exit_code;
  try {
    folder->finish(outcome.run);
  } catch (const std::exception& e) {
    outcome.exit_code = 1;
    outcome.folder_error = "output folder " + options.out_dir.string() + ": " + e.what();
  }
  // Published: the checkpoint says so, and a --resume is refused.
  if (options.checkpoint && outcome.exit_code != 1) {
    try {
      checkpoint::Snapshot done;
      done.graph_sha256 = plan.graph_sha256;
      done.run_id = plan.run_id;
      done.finished = true;
      checkpoint::write_snapshot(plan.dir, done);
    } catch (const std::exception& e) {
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
