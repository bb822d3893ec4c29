// driftflow allan FILE --rate HZ: the Allan deviation of one recorded
// column, as JSON on stdout. Runs the graph file_source -> allan_sink with
// the engine (no second implementation) and prints its allan.json.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "cli/graph_session.hpp"
#include "cli/verb.hpp"

namespace driftflow::cli {
namespace {

// A string literal of protobuf text format.
std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + '"';
}

struct AllanArgs {
  std::string file;
  double rate = 0.0;
  std::string column = "1";
  std::string unit;
  std::string tau = "octave";
  std::string ci = "chi2";
  std::string label;
  std::string delimiter = "auto";
  int skip_lines = 0;
  std::string keep;  // --out: keep the result files there
};

std::string graph_text(const AllanArgs& a) {
  std::ostringstream g;
  auto param = [&](const char* key, const std::string& value) {
    g << "  param { key: " << quoted(key) << " value: " << quoted(value) << " }\n";
  };
  g << "name: \"allan\"\nnode {\n  name: \"source\"\n  plugin: \"file_source\"\n"
    << "  output_stream: \"samples\"\n";
  param("path", a.file);
  param("columns", a.column);
  param("sample_rate_hz", std::to_string(a.rate));
  param("unit", a.unit);
  param("label", a.label);
  param("delimiter", a.delimiter);
  param("skip_lines", std::to_string(a.skip_lines));
  g << "}\nnode {\n  name: \"allan\"\n  plugin: \"allan_sink\"\n  input_stream: \"in:samples\"\n";
  param("tau", a.tau);
  param("ci", a.ci);
  param("title", "Allan deviation of " + a.label);
  g << "}\n";
  return g.str();
}

int allan_verb(const std::vector<std::string>& args) {
  namespace po = boost::program_options;
  GraphOptions options;
  AllanArgs a;
  po::options_description description("allan options");
  description.add_options()("file", po::value(&a.file)->required(), "recorded series (CSV/text)")(
      "rate", po::value(&a.rate)->required(), "sample rate in Hz")(
      "column", po::value(&a.column), "1-based column number or header name (default 1)")(
      "unit", po::value(&a.unit), "unit of the values, e.g. m/s^2 (enables the mg values)")(
      "tau", po::value(&a.tau), "tau grid: octave (default), decade or all")(
      "ci", po::value(&a.ci), "confidence interval: chi2 (default) or simple")(
      "label", po::value(&a.label), "stream label in the JSON (default: the file name)")(
      "delimiter", po::value(&a.delimiter), "auto (default), comma, semicolon, tab, space")(
      "skip-lines", po::value(&a.skip_lines), "header lines to skip (default 0)")(
      "out", po::value(&a.keep), "also keep allan.json/.csv/.svg in this folder");
  add_graph_options(description, options);
  po::positional_options_description positional;
  positional.add("file", 1);
  po::variables_map vm;
  const std::string usage =
      "driftflow allan FILE --rate HZ [--column K] [--unit U] [--tau octave|decade|all]";
  if (auto code = parse_verb_args(args, usage, description, positional, vm)) return *code;
  if (a.tau != "octave" && a.tau != "decade" && a.tau != "all") {
    std::cerr << "driftflow allan: --tau: expected octave, decade or all, got '" << a.tau
              << "'\nusage: " << usage << '\n';
    return kExitUsage;
  }
  if (a.label.empty()) a.label = std::filesystem::path(a.file).filename().string();

  // Results go to a private folder unless --out keeps them.
  namespace fs = std::filesystem;
  const bool keep = !a.keep.empty();
  const fs::path dir =
      keep ? fs::path(a.keep)
           : fs::temp_directory_path() / ("driftflow-allan-" + std::to_string(::getpid()));
  options.out_dir = dir.string();
  struct Cleanup {
    fs::path dir;
    bool active;
    ~Cleanup() {
      std::error_code ignored;
      if (active) fs::remove_all(dir, ignored);
    }
  } cleanup{dir, !keep};

  const Registry registry = make_registry(options);
  std::optional<ResolvedGraph> graph;
  try {
    graph = prepare_graph(parse_graph_text(graph_text(a), "driftflow allan"), registry, options);
  } catch (const GraphError& e) {
    std::cerr << e.what() << '\n';
  }
  if (!graph) return kExitUsage;
  const int code = run_prepared_graph(*graph, options);
  if (code != kExitOk) return code;

  std::ifstream json(dir / "allan.json");
  if (!json) {
    std::cerr << "driftflow allan: the graph ran but wrote no " << (dir / "allan.json") << '\n';
    return kExitFailure;
  }
  std::cout << json.rdbuf();
  return kExitOk;
}

const RegisterVerb registered{
    {"allan", "overlapping Allan deviation of one recorded column, as JSON", allan_verb}};

}  // namespace
}  // namespace driftflow::cli
