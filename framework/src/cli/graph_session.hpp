#pragma once
// What the graph verbs (run, validate, dot, and the verbs that run a small
// graph under the hood such as allan and identify) share: common options,
// loading + validation with exit code 2 on a graph error, and running.
#include <boost/program_options.hpp>
#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "graph/graph_model.hpp"
#include "host/registry.hpp"

namespace driftflow::cli {

struct GraphOptions {
  std::vector<std::string> plugin_paths;
  std::vector<std::string> sets;  // NODE.PARAM=VALUE or network.STREAM.FIELD=VALUE (--set)
  std::string out_dir;            // empty: out/<graph name>
  std::string monitor;            // HOST:PORT of a monitor on every stream (--monitor); empty: none
  std::string checkpoint_dir;     // --checkpoint DIR; empty: no checkpoints
  std::string checkpoint_every = "10s";
  bool resume = false;
  // The graph runs here once validated (`run`; the graphs the allan and
  // identify verbs build have no network bindings): a key file absent on
  // this host is then a problem, not a warning.
  bool runs_here = false;
};

// Adds --plugin-path (every verb that loads plugins takes it); --set and
// --out are added by load_graph_verb where a verb asks for them.
void add_graph_options(boost::program_options::options_description& options, GraphOptions& values);

// Parses verb arguments; prints help and returns kExitOk, or prints the
// usage error and returns kExitUsage; std::nullopt means "go on".
std::optional<int> parse_verb_args(
    const std::vector<std::string>& args, const std::string& usage,
    const boost::program_options::options_description& options,
    const boost::program_options::positional_options_description& positional,
    boost::program_options::variables_map& vm);

Registry make_registry(const GraphOptions& options);

// Applies --set and validates; prints every problem to stderr and returns
// std::nullopt on a graph error.
// Where a run of the graph writes its results: --out, or out/<graph name>.
std::filesystem::path output_folder(const ResolvedGraph& graph, const GraphOptions& options);

std::optional<ResolvedGraph> prepare_graph(ParsedGraph parsed, const Registry& registry,
                                           const GraphOptions& options);

// The front of every verb that takes one GRAPH argument: parses the verb's
// arguments (GRAPH, --plugin-path, and --set / --out when asked for), then
// loads and validates the graph. Returns the exit code to stop with (help,
// usage or graph error, already printed) or the validated graph.
enum GraphVerbFlags { kWithSet = 1, kWithOut = 2, kWithMonitor = 4, kWithCheckpoint = 8 };
std::variant<int, ResolvedGraph> load_graph_verb(const std::vector<std::string>& args,
                                                 const std::string& usage, int flags,
                                                 GraphOptions& options);

// "10s", "500ms", "2min", "1h" or plain seconds, between 1 ms and a year;
// nullopt otherwise.
std::optional<std::chrono::nanoseconds> parse_duration(const std::string& text);
// A graph's `checkpoint { dir every }` block, where the command line left
// them unset (--checkpoint, --checkpoint-every when `every_given` is
// false). Throws GraphError naming file:line for a bad one.
void apply_checkpoint_block(const ParsedGraph& parsed, bool every_given, GraphOptions& options);

// Runs and reports; returns the exit code.
int run_prepared_graph(const ResolvedGraph& graph, const GraphOptions& options);

}  // namespace driftflow::cli
