#include "cli/graph_session.hpp"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>

#include "cli/verb.hpp"
#include "engine/engine.hpp"
#include "graph/attach_monitor.hpp"
#include "graph/file_uses.hpp"
#include "net/stream_binding.hpp"
#include "results/run_folder.hpp"
#include "session/graph_run.hpp"

namespace driftflow::cli {
namespace po = boost::program_options;

void add_graph_options(po::options_description& options, GraphOptions& values) {
  options.add_options()("plugin-path", po::value(&values.plugin_paths)->composing(),
                        "extra folder to search for plugins first (repeatable); then "
                        "$DRIFTFLOW_PLUGIN_PATH, the build tree, the install prefix");
}

std::variant<int, ResolvedGraph> load_graph_verb(const std::vector<std::string>& args,
                                                 const std::string& usage, int flags,
                                                 GraphOptions& options) {
  std::string graph_file;
  po::options_description description("options");
  description.add_options()("graph", po::value(&graph_file)->required(), "graph file (.pbtxt)");
  add_graph_options(description, options);
  if ((flags & kWithSet) != 0) {
    description.add_options()(
        "set", po::value(&options.sets)->composing(),
        "override a parameter, NODE.PARAM=VALUE, or a network binding field, "
        "network.STREAM.FIELD=VALUE (e.g. network.raw.endpoint=tcp://host:5555); repeatable");
  }
  if ((flags & kWithOut) != 0) {
    description.add_options()("out", po::value(&options.out_dir),
                              "folder for result files (default out/<graph name>)");
  }
  if ((flags & kWithMonitor) != 0) {
    description.add_options()(
        "monitor", po::value(&options.monitor),
        "serve a live view of every stream in a browser on HOST:PORT (PORT alone: "
        "127.0.0.1:PORT; 0: any free port); beyond loopback a token is required and printed "
        "(docs/monitor.md)");
  }
  if ((flags & kWithCheckpoint) != 0) {
    description.add_options()(
        "checkpoint", po::value(&options.checkpoint_dir),
        "take aligned checkpoints into DIR: every node's state and the sinks' output, "
        "committed whole, so that a killed run can go on with --resume (docs/checkpoint.md)")(
        "checkpoint-every", po::value(&options.checkpoint_every),
        "time between checkpoints: 10s (default), 500ms, 2min, or seconds")(
        "resume", po::bool_switch(&options.resume),
        "go on from DIR's last committed checkpoint: every node restored, sinks' output cut "
        "back to it, sources continue from their saved positions");
  }
  po::positional_options_description positional;
  positional.add("graph", 1);
  po::variables_map vm;
  if (auto code = parse_verb_args(args, usage, description, positional, vm)) return *code;
  const Registry registry = make_registry(options);
  try {
    ParsedGraph parsed = parse_graph_file(graph_file);
    if ((flags & kWithCheckpoint) != 0) {
      apply_checkpoint_block(parsed, vm.count("checkpoint-every") != 0, options);
      if (options.checkpoint_dir.empty() && (options.resume || vm.count("checkpoint-every") != 0)) {
        std::cerr << "driftflow: " << (options.resume ? "--resume" : "--checkpoint-every")
                  << " needs --checkpoint DIR (or a checkpoint block in the graph)\nusage: "
                  << usage << "\n(see --help)\n";
        return kExitUsage;
      }
      if (!options.checkpoint_dir.empty() && !parse_duration(options.checkpoint_every)) {
        std::cerr << "driftflow: --checkpoint-every '" << options.checkpoint_every
                  << "': give a time from 1ms to a year, such as 10s, 500ms or 2min\n";
        return kExitUsage;
      }
    }
    if (auto graph = prepare_graph(std::move(parsed), registry, options)) {
      return std::move(*graph);
    }
  } catch (const GraphError& e) {
    std::cerr << e.what() << '\n';
  }
  return kExitUsage;
}

std::optional<int> parse_verb_args(const std::vector<std::string>& args, const std::string& usage,
                                   const po::options_description& options,
                                   const po::positional_options_description& positional,
                                   po::variables_map& vm) {
  po::options_description all(options);
  all.add_options()("help,h", "show this help");
  try {
    po::store(po::command_line_parser(args).options(all).positional(positional).run(), vm);
    if (vm.count("help")) {
      std::cout << "usage: " << usage << "\n\n" << all << '\n';
      return kExitOk;
    }
    po::notify(vm);
  } catch (const po::error& e) {
    std::cerr << "driftflow: " << e.what() << "\nusage: " << usage << "\n(see --help)\n";
    return kExitUsage;
  }
  return std::nullopt;
}

Registry make_registry(const GraphOptions& options) {
  std::vector<std::filesystem::path> dirs(options.plugin_paths.begin(), options.plugin_paths.end());
  // A mistyped folder would otherwise be passed over without a word (bad
  // libraries inside a good one are warned about by the registry).
  for (const auto& dir : dirs) {
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) {
      std::cerr << "driftflow: warning: --plugin-path " << dir.string()
                << " is not a folder; no plugins are loaded from it\n";
    }
  }
  return Registry(std::move(dirs));
}

std::filesystem::path output_folder(const ResolvedGraph& graph, const GraphOptions& options) {
  return options.out_dir.empty() ? std::filesystem::path("out") / graph.name
                                 : std::filesystem::path(options.out_dir);
}

std::optional<ResolvedGraph> prepare_graph(ParsedGraph parsed, const Registry& registry,
                                           const GraphOptions& options) {
  try {
    // With --monitor, `--set monitor.KEY=VALUE` sets KEY on every monitor
    // node (the file has no node of that name).
    std::vector<std::string> for_monitor;
    for (const auto& assignment : options.sets) {
      try {
        apply_override(parsed, assignment);
      } catch (const GraphError&) {
        if (options.monitor.empty()) throw;
        for_monitor.push_back(assignment);
      }
    }
    ResolvedGraph graph = resolve_graph(parsed, registry);
    if (!options.monitor.empty()) {
      std::map<std::string, std::string> monitor_params;
      for (const auto& assignment : for_monitor) {
        const auto dot = assignment.find('.'), equals = assignment.find('=');
        if (assignment.rfind("monitor.", 0) != 0 || equals == std::string::npos || equals < dot) {
          apply_override(parsed, assignment);  // throws the error it threw before
          continue;
        }
        monitor_params[assignment.substr(dot + 1, equals - dot - 1)] =
            assignment.substr(equals + 1);
      }
      attach_monitor(parsed, graph, options.monitor, monitor_params);
      graph = resolve_graph(parsed, registry);
    }
    // One problem a line, as resolve_graph's.
    const auto refuse = [](const std::vector<std::string>& lines, const std::string& after) {
      std::string text;
      for (const auto& line : lines) text += (text.empty() ? "" : "\n") + line;
      throw GraphError(text + after);
    };
    const auto conflicts = file_use_conflicts(graph, output_folder(graph, options));
    if (!conflicts.empty()) refuse(conflicts, "");
    if (options.runs_here && !graph.absent_key_files.empty()) {
      refuse(graph.absent_key_files, "\n(driftflow keygen NAME writes NAME.key and NAME.pub)");
    }
    for (const auto& line : graph.absent_key_files)
      std::cerr << "driftflow: warning: " << line << "; the run needs it\n";
    // A graph a verb builds from its options has said its own warnings.
    if (graph.from_file) {
      for (const auto& line : graph.warnings) std::cerr << "driftflow: warning: " << line << '\n';
    }
    return graph;
  } catch (const GraphError& e) {
    std::cerr << e.what() << '\n';
    return std::nullopt;
  }
}

void apply_checkpoint_block(const ParsedGraph& parsed, bool every_given, GraphOptions& options) {
  if (!parsed.config.has_checkpoint()) return;
  const auto& block = parsed.config.checkpoint();
  const std::string where = parsed.checkpoint_where.prefix() + "checkpoint ";
  if (options.checkpoint_dir.empty()) {
    if (block.dir().empty()) throw GraphError(where + "has no dir: give the folder to keep it in");
    try {
      options.checkpoint_dir = net::expand_environment(block.dir(), "checkpoint.dir");
    } catch (const std::exception& e) {
      throw GraphError(where + e.what());
    }
  }
  if (!block.every().empty()) {
    if (!parse_duration(block.every())) {
      throw GraphError(where + "every '" + block.every() +
                       "': give a time from 1ms to a year, such as 10s, 500ms or 2min");
    }
    if (!every_given) options.checkpoint_every = block.every();
  }
}

std::optional<std::chrono::nanoseconds> parse_duration(const std::string& text) {
  double value = 0;
  std::size_t used = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  const std::string unit = text.substr(used);
  const double seconds = unit.empty() || unit == "s" ? value
                         : unit == "ms"              ? value * 1e-3
                         : unit == "min"             ? value * 60
                         : unit == "h"               ? value * 3600
                                                     : -1;
  // At least a millisecond, at most a year: a marker per batch, or never,
  // is not what anyone means.
  if (!std::isfinite(seconds) || seconds < 1e-3 || seconds > 3.2e7) return std::nullopt;
  return std::chrono::nanoseconds(static_cast<std::int64_t>(seconds * 1e9));
}

int run_prepared_graph(const ResolvedGraph& graph, const GraphOptions& options) {
  GraphRunOptions run;
  run.out_dir = output_folder(graph, options);
  run.overrides = options.sets;
  run.stop_signal = &stop_signal();
  if (!options.checkpoint_dir.empty()) {
    run.checkpoint = CheckpointRequest{options.checkpoint_dir,
                                       *parse_duration(options.checkpoint_every), options.resume};
  }
  const GraphRunOutcome outcome = run_and_publish(graph, run);
  if (!outcome.refused.empty()) {
    std::cerr << "driftflow: " << outcome.refused << '\n';
    return outcome.exit_code;
  }
  if (outcome.output_folder_problem) {
    std::cerr << "driftflow: " << outcome.folder_error << " (give another with --out)\n";
    return outcome.exit_code;
  }
  if (outcome.run.exit_code == 1) {
    std::cerr << "driftflow: graph '" << graph.name << "' failed: " << outcome.run.error << '\n';
  }
  if (!outcome.folder_error.empty()) std::cerr << "driftflow: " << outcome.folder_error << '\n';
  if (outcome.kept_for_resume) {
    std::cerr << "driftflow: stopped by signal " << outcome.exit_code - 128
              << " before the end of its input; nothing published: continue it with --resume "
              << "(checkpoint " << outcome.run.checkpoint_committed << " in "
              << options.checkpoint_dir << ")\n";
  } else if (outcome.exit_code > 128) {
    std::cerr << "driftflow: stopped by signal " << outcome.exit_code - 128
              << "; sources stopped, results written\n";
  }
  return outcome.exit_code;
}

}  // namespace driftflow::cli
