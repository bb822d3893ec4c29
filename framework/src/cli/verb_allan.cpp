// driftflow allan FILE --rate HZ: the Allan deviation and noise terms of
// recorded columns, as JSON on stdout, optionally Kalibr's imu.yaml. Runs
// the graph file_source -> allan_sink with the engine (no second
// implementation) and prints its allan.json.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <tuple>

#include "cli/graph_session.hpp"
#include "cli/record_source.hpp"
#include "cli/scratch_dir.hpp"
#include "cli/verb.hpp"
#include "driftflow/text.hpp"
#include "driftflow/units.hpp"
#include "session/quoted.hpp"

namespace driftflow::cli {
namespace {

struct AllanArgs {
  RecordOptions record;
  double rate = 0.0;
  std::string unit;
  std::string names;
  std::string kalibr;  // --kalibr: write Kalibr's imu.yaml here
  double kalibr_inflation = 1.0;
  std::string fit_terms = "Q,N,B,K";
  std::string tau = "octave";
  std::string ci = "chi2";
  std::string label;
  std::string keep;  // --out: keep the result files there
};

std::string graph_text(const AllanArgs& a) {
  std::ostringstream g;
  auto param = [&](const char* key, const std::string& value) {
    g << "  param { key: " << quoted(key) << " value: " << quoted(value) << " }\n";
  };
  g << "name: \"allan\"\nnode {\n  name: \"source\"\n  plugin: \"file_source\"\n"
    << "  output_stream: \"samples\"\n";
  g << record_params(a.record);
  param("sample_rate_hz", shortest_text(a.rate));
  // Several units (one per column) go to the sink; the source carries one.
  const bool per_column_units = a.unit.find(',') != std::string::npos;
  param("unit", per_column_units ? "" : a.unit);
  param("label", a.label);
  g << "}\nnode {\n  name: \"allan\"\n  plugin: \"allan_sink\"\n  input_stream: \"in:samples\"\n";
  param("tau", a.tau);
  param("ci", a.ci);
  if (per_column_units) param("channel_units", a.unit);
  if (!a.names.empty()) param("channel_names", a.names);
  param("fit_terms", a.fit_terms);
  if (!a.kalibr.empty()) {
    param("kalibr_file", "imu.yaml");
    param("kalibr_inflation", shortest_text(a.kalibr_inflation));
  }
  param("title", "Allan deviation of " + a.label);
  g << "}\n";
  return g.str();
}

int allan_verb(const std::vector<std::string>& args) {
  namespace po = boost::program_options;
  GraphOptions options;
  AllanArgs a;
  po::options_description description("allan options");
  description.add_options()("file", po::value(&a.record.path)->required(),
                            "recorded series (text, or raw f32/f64)")(
      "format", po::value(&a.record.format),
      "csv, f32 or f64 (raw little-endian, interleaved); default: from the extension "
      "(.f32, .f64, else csv)")("channels", po::value(&a.record.channels),
                                "binary: interleaved channels, each analysed (default 1)")(
      "rate", po::value(&a.rate)->required(), "sample rate in Hz")(
      "column", po::value(&a.record.columns),
      "1-based column number or header name (default 1); several, comma-separated, "
      "analyse each (e.g. 6,7,8,9,10,11 for accel and gyro x/y/z)")(
      "columns", po::value(&a.record.columns), "the same as --column")(
      "unit", po::value(&a.unit),
      "unit of the values, e.g. m/s^2 (enables the mg values), or one per column, "
      "comma-separated (e.g. m/s^2,m/s^2,m/s^2,rad/s,rad/s,rad/s)")(
      "names", po::value(&a.names), "channel names, one per column, comma-separated")(
      "fit-terms", po::value(&a.fit_terms),
      "noise terms to fit, any of Q,N,B,K,R (default Q,N,B,K)")(
      "kalibr", po::value(&a.kalibr),
      "also write Kalibr's IMU noise file (imu.yaml) to this path: N and K of the "
      "acceleration and angular-rate columns, in SI units")(
      "kalibr-inflation", po::value(&a.kalibr_inflation),
      "factor applied to the Kalibr values (default 1: as fitted)")(
      "tau", po::value(&a.tau), "tau grid: octave (default), decade or all")(
      "ci", po::value(&a.ci), "confidence interval: chi2 (default) or simple")(
      "label", po::value(&a.label), "stream label in the JSON (default: the file name)")(
      "out", po::value(&a.keep), "also keep allan.json/.csv/.svg in this folder");
  add_text_record_options(description, a.record);
  add_graph_options(description, options);
  po::positional_options_description positional;
  positional.add("file", 1);
  po::variables_map vm;
  const std::string usage =
      "driftflow allan FILE --rate HZ [--column K[,K...]] [--unit U[,U...]] "
      "[--tau octave|decade|all] [--kalibr imu.yaml]";
  if (auto code = parse_verb_args(args, usage, description, positional, vm)) return *code;
  if (a.tau != "octave" && a.tau != "decade" && a.tau != "all") {
    std::cerr << "driftflow allan: --tau: expected octave, decade or all, got '" << a.tau
              << "'\nusage: " << usage << '\n';
    return kExitUsage;
  }
  const Registry registry = make_registry(options);
  try {
    const bool binary = record_format(a.record) != "csv";
    for (const char* text_only : {"column", "columns", "delimiter", "skip-lines", "header-line"}) {
      if (binary && vm.count(text_only)) {
        throw std::invalid_argument(std::string("--") + text_only +
                                    " applies to text records; a binary record's " +
                                    "channels are all analysed (--channels)");
      }
    }
    const std::string rate = shortest_text(a.rate);
    const std::string inflation = shortest_text(a.kalibr_inflation);
    for (const auto& [option, plugin, param, value] :
         {std::tuple<const char*, const char*, const char*, const std::string&>{
              "--rate", "file_source", "sample_rate_hz", rate},
          {"--ci", "allan_sink", "ci", a.ci},
          {"--kalibr-inflation", "allan_sink", "kalibr_inflation", inflation}}) {
      const std::string why = option_problem(registry, option, plugin, param, value);
      if (!why.empty()) throw std::invalid_argument(why);
    }
    if (const std::string why = record_problem(registry, a.record); !why.empty())
      throw std::invalid_argument(why);
    // One unit for all, or one per column.
    const auto count = [](const std::string& list) {
      return static_cast<std::size_t>(std::count(list.begin(), list.end(), ',')) + 1;
    };
    const std::size_t channels =
        binary ? static_cast<std::size_t>(a.record.channels) : count(a.record.columns);
    if (a.unit.find(',') != std::string::npos && count(a.unit) != channels) {
      throw std::invalid_argument("--unit " + a.unit + ": " + std::to_string(count(a.unit)) +
                                  " units for " + std::to_string(channels) +
                                  " channel(s); give one, or one per column");
    }
    // Said as the option, not as a line of the graph built from it.
    for (const std::string& unit : split_units(a.unit)) {
      if (const auto meant = likely_meant_unit(unit)) {
        std::cerr << "driftflow allan: warning: --unit " << a.unit << ": '" << unit
                  << "' is not a unit driftflow knows (docs/units.md), so nothing converts it; "
                  << "did you mean '" << *meant << "'?\n";
      }
    }
    if (!a.names.empty() && count(a.names) != channels) {
      throw std::invalid_argument("--names " + a.names + ": " + std::to_string(count(a.names)) +
                                  " names for " + std::to_string(channels) +
                                  " channel(s); give one per column");
    }
  } catch (const std::invalid_argument& e) {
    std::cerr << "driftflow allan: " << e.what() << "\nusage: " << usage << '\n';
    return kExitUsage;
  }
  if (a.label.empty()) a.label = std::filesystem::path(a.record.path).filename().string();

  // Results go to a private folder unless --out keeps them.
  namespace fs = std::filesystem;
  const bool keep = !a.keep.empty();
  std::optional<ScratchDir> scratch;
  if (!keep) {
    try {
      scratch.emplace("driftflow-allan");
    } catch (const std::runtime_error& e) {
      std::cerr << "driftflow allan: " << e.what() << '\n';
      return kExitFailure;
    }
  }
  const fs::path dir = keep ? fs::path(a.keep) : scratch->path();
  options.out_dir = dir.string();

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
  if (!a.kalibr.empty()) {
    // Copied out of the result folder (which may be temporary), atomically:
    // an imu.yaml is either the new one or untouched.
    const fs::path target(a.kalibr);
    const fs::path tmp = target.string() + ".tmp";
    std::error_code error;
    fs::copy_file(dir / "imu.yaml", tmp, fs::copy_options::overwrite_existing, error);
    if (!error) fs::rename(tmp, target, error);
    if (error) {
      std::error_code ignored;
      fs::remove(tmp, ignored);
      std::cerr << "driftflow allan: --kalibr: cannot write " << target << ": " << error.message()
                << '\n';
      return kExitFailure;
    }
  }
  std::cout << json.rdbuf();
  return kExitOk;
}

const RegisterVerb registered{
    {"allan", "overlapping Allan deviation and IEEE noise terms of recorded columns, as JSON",
     allan_verb}};

}  // namespace
}  // namespace driftflow::cli
