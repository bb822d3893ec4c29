// driftflow identify FILE: the model identifier on one column of a file, as a
// small graph (file_source -> model_identifier -> null_sink) run like any
// other; identify.json is printed to stdout. No second code path.

#include <charconv>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <tuple>

#include "cli/graph_session.hpp"
#include "cli/record_source.hpp"
#include "cli/scratch_dir.hpp"
#include "cli/verb.hpp"
#include "session/quoted.hpp"

namespace driftflow::cli {
namespace {

int identify_verb(const std::vector<std::string>& args) {
  namespace po = boost::program_options;
  GraphOptions options;
  RecordOptions record;
  std::string criterion = "aic";
  int max_p = 3, max_q = 3;
  po::options_description description("identify options");
  description.add_options()("file", po::value(&record.path)->required(),
                            "data file (csv, f32, f64)")(
      "format", po::value(&record.format),
      "csv, f32 or f64 (raw little-endian, interleaved); default: from the extension "
      "(.f32, .f64, else csv)")(
      "column", po::value(&record.columns),
      "column: 1-based index or header name (default 1); of a binary record, the channel")(
      "channels", po::value(&record.channels), "binary: interleaved channels (default 1)")(
      "max-p", po::value(&max_p), "largest AR order (default 3)")("max-q", po::value(&max_q),
                                                                  "largest MA order (default 3)")(
      "criterion", po::value(&criterion), "aic or bic (default aic)")(
      "center", "remove the mean before the analysis")(
      "no-restarts",
      "no perturbed restarts of the ARMA searches (up to twice as fast; some candidates' "
      "maxima lower)");
  add_text_record_options(description, record);
  add_graph_options(description, options);
  po::positional_options_description positional;
  positional.add("file", 1);
  po::variables_map vm;
  if (auto code = parse_verb_args(
          args,
          "driftflow identify FILE [--format csv|f32|f64] [--column K] [--skip-lines N] "
          "[--max-p 3] [--max-q 3] [--criterion aic|bic] [--center] [--no-restarts]",
          description, positional, vm)) {
    return *code;
  }
  const Registry registry = make_registry(options);
  // Of a binary record, --column picks one of its interleaved channels.
  std::string channel = "0";
  try {
    const std::string max_p_text = std::to_string(max_p), max_q_text = std::to_string(max_q);
    for (const auto& [option, param, value] :
         {std::tuple<const char*, const char*, const std::string&>{"--max-p", "max_p", max_p_text},
          {"--max-q", "max_q", max_q_text},
          {"--criterion", "criterion", criterion}}) {
      const std::string why = option_problem(registry, option, "model_identifier", param, value);
      if (!why.empty()) throw std::invalid_argument(why);
    }
    const bool binary = record_format(record) != "csv";
    if (const std::string why = record_problem(registry, record); !why.empty())
      throw std::invalid_argument(why);
    if (record.columns.find(',') != std::string::npos) {
      throw std::invalid_argument("--column " + record.columns +
                                  ": identify analyses one column; run it once per column");
    }
    for (const char* text_only : {"delimiter", "skip-lines", "header-line"}) {
      if (binary && vm.count(text_only))
        throw std::invalid_argument(std::string("--") + text_only + " applies to text records");
    }
    if (binary) {
      int k = 0;
      const auto [end, ec] =
          std::from_chars(record.columns.data(), record.columns.data() + record.columns.size(), k);
      if (ec != std::errc() || end != record.columns.data() + record.columns.size() || k < 1 ||
          k > record.channels) {
        throw std::invalid_argument("--column " + record.columns + ": a binary record of " +
                                    std::to_string(record.channels) +
                                    " channel(s) takes a channel number in [1, " +
                                    std::to_string(record.channels) + "]");
      }
      channel = std::to_string(k - 1);
    }
  } catch (const std::invalid_argument& e) {
    std::cerr << "driftflow identify: " << e.what() << '\n';
    return kExitUsage;
  }
  std::optional<ScratchDir> scratch;
  try {
    scratch.emplace("driftflow-identify");
  } catch (const std::runtime_error& e) {
    std::cerr << "driftflow identify: " << e.what() << '\n';
    return kExitFailure;
  }
  const std::filesystem::path out_dir = scratch->path();
  options.out_dir = out_dir.string();
  std::ostringstream graph;
  graph << "name: \"identify\"\n"
        << "node { name: \"source\" plugin: \"file_source\" output_stream: \"raw\"\n"
        << record_params(record) << "}\n"
        << "node { name: \"identifier\" plugin: \"model_identifier\" input_stream: \"in:raw\"\n"
        << "  output_stream: \"out:passed\"\n"
        << "  param { key: \"channel\" value: \"" << channel << "\" }\n"
        << "  param { key: \"on_stop\" value: \"abandon\" }\n"
        << "  param { key: \"max_p\" value: \"" << max_p << "\" }\n"
        << "  param { key: \"max_q\" value: \"" << max_q << "\" }\n"
        << "  param { key: \"criterion\" value: " << quoted(criterion) << " }\n"
        << "  param { key: \"center\" value: \"" << (vm.count("center") ? "true" : "false")
        << "\" }\n"
        << "  param { key: \"restarts\" value: \"" << (vm.count("no-restarts") ? "false" : "true")
        << "\" } }\n"
        << "node { name: \"sink\" plugin: \"null_sink\" input_stream: \"passed\"\n"
        << "  param { key: \"quiet\" value: \"true\" } }\n";
  std::optional<ResolvedGraph> resolved;
  try {
    resolved = prepare_graph(parse_graph_text(graph.str(), "identify"), registry, options);
  } catch (const GraphError& e) {
    std::cerr << e.what() << '\n';
  }
  if (!resolved) return kExitUsage;
  const int code = run_prepared_graph(*resolved, options);
  if (code == kExitOk) {
    std::ifstream in(out_dir / "identify.json");
    std::cout << in.rdbuf();
  }
  return code;
}

const RegisterVerb registered{
    {"identify", "ADF, ACF/PACF and ARMA order selection of one column, as JSON", identify_verb}};

}  // namespace
}  // namespace driftflow::cli
