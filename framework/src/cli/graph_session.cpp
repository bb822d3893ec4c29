#include "cli/graph_session.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>

#include "cli/run_provenance.hpp"
#include "cli/verb.hpp"
#include "engine/engine.hpp"
#include "graph/file_uses.hpp"
#include "results/run_folder.hpp"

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
  po::positional_options_description positional;
  positional.add("graph", 1);
  po::variables_map vm;
  if (auto code = parse_verb_args(args, usage, description, positional, vm)) return *code;
  const Registry registry = make_registry(options);
  try {
    if (auto graph = prepare_graph(parse_graph_file(graph_file), registry, options)) {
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
  return Registry(std::move(dirs));
}

std::filesystem::path output_folder(const ResolvedGraph& graph, const GraphOptions& options) {
  return options.out_dir.empty() ? std::filesystem::path("out") / graph.name
                                 : std::filesystem::path(options.out_dir);
}

std::optional<ResolvedGraph> prepare_graph(ParsedGraph parsed, const Registry& registry,
                                           const GraphOptions& options) {
  try {
    for (const auto& assignment : options.sets) apply_override(parsed, assignment);
    ResolvedGraph graph = resolve_graph(parsed, registry);
    const auto conflicts = file_use_conflicts(graph, output_folder(graph, options));
    if (!conflicts.empty()) {
      std::string text;
      for (const auto& line : conflicts) text += (text.empty() ? "" : "\n") + line;
      throw GraphError(text);
    }
    return graph;
  } catch (const GraphError& e) {
    std::cerr << e.what() << '\n';
    return std::nullopt;
  }
}

namespace {

// Made and tried before any node starts, so a bad --out costs no work:
// nullopt when a file can be created in it.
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

}  // namespace

int run_prepared_graph(const ResolvedGraph& graph, const GraphOptions& options) {
  const auto out_dir = output_folder(graph, options);
  if (const auto problem = unusable_output_folder(out_dir)) {
    std::cerr << "driftflow: output folder " << out_dir.string() << ": " << *problem
              << " (give another with --out)\n";
    return kExitUsage;
  }
  const auto log = [](const std::string& line) { std::cerr << line << '\n'; };
  std::optional<results::RunFolder> folder;
  try {
    folder.emplace(out_dir, graph.name, log);
  } catch (const std::exception& e) {
    std::cerr << "driftflow: output folder " << out_dir.string() << ": " << e.what()
              << " (give another with --out)\n";
    return kExitUsage;
  }
  folder->set_provenance(run_provenance(graph, options));
  RunOptions run;
  run.output_dir = folder->staging();
  run.stop_signal = &stop_signal();
  const RunResult result = run_graph(graph, run);
  if (result.exit_code == 1) {
    std::cerr << "driftflow: graph '" << graph.name << "' failed: " << result.error << '\n';
  }
  try {
    folder->finish(result);
  } catch (const std::exception& e) {
    std::cerr << "driftflow: output folder " << out_dir.string() << ": " << e.what() << '\n';
    return kExitFailure;
  }
  if (result.exit_code > 128) {
    std::cerr << "driftflow: stopped by signal " << result.exit_code - 128
              << "; sources stopped, results written\n";
  }
  return result.exit_code;
}

}  // namespace driftflow::cli
