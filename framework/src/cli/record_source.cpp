#include "cli/record_source.hpp"

#include <filesystem>
#include <map>
#include <stdexcept>
#include <tuple>

#include "driftflow/params.hpp"
#include "session/quoted.hpp"

namespace driftflow::cli {

std::string record_format(const RecordOptions& record) {
  std::string format = record.format;
  if (format.empty()) {
    const std::string extension = std::filesystem::path(record.path).extension().string();
    format = extension == ".f32" ? "f32" : extension == ".f64" ? "f64" : "csv";
  }
  if (format != "csv" && format != "f32" && format != "f64") {
    throw std::invalid_argument("--format: expected csv, f32 or f64, got '" + format + "'");
  }
  if (format == "csv" && record.channels != 1) {
    throw std::invalid_argument("--channels applies to binary records (f32, f64); '" + record.path +
                                "' is read as text: give --column instead");
  }
  return format;
}

std::string record_params(const RecordOptions& record) {
  const std::string format = record_format(record);
  auto param = [](const std::string& key, const std::string& value) {
    return "  param { key: " + quoted(key) + " value: " + quoted(value) + " }\n";
  };
  std::string out = param("path", record.path) + param("format", format);
  if (format == "csv") {
    out += param("columns", record.columns) + param("delimiter", record.delimiter) +
           param("skip_lines", std::to_string(record.skip_lines)) +
           param("header_line", std::to_string(record.header_line));
  } else {
    out += param("channels", std::to_string(record.channels));
  }
  return out;
}

std::string option_problem(const Registry& registry, const std::string& option,
                           const std::string& plugin, const std::string& param,
                           const std::string& value) {
  const auto loaded = registry.find(plugin);
  if (!loaded) return {};
  for (const ParamSpec& spec : loaded->info().params) {
    if (spec.name != param) continue;
    const std::string why = check_param_value(spec, value);
    return why.empty() ? why : option + " " + value + ": " + why;
  }
  return {};
}

std::string record_problem(const Registry& registry, const RecordOptions& record) {
  const std::string format = record_format(record);
  const bool text = format == "csv";
  const std::string channels = std::to_string(record.channels);
  const std::string skip_lines = std::to_string(record.skip_lines);
  const std::string header_line = std::to_string(record.header_line);
  for (const auto& [option, param, value] :
       {std::tuple<const char*, const char*, const std::string&>{"--channels", "channels",
                                                                 channels},
        {"--delimiter", "delimiter", record.delimiter},
        {"--skip-lines", "skip_lines", skip_lines},
        {"--header-line", "header_line", header_line}}) {
    if (text == (std::string(param) == "channels")) continue;
    if (std::string why = option_problem(registry, option, "file_source", param, value);
        !why.empty()) {
      return why;
    }
  }
  if (text && record.header_line > record.skip_lines) {
    return "--header-line " + header_line +
           ": the column names are one of the lines skipped; give " + "--skip-lines " +
           header_line + " or more";
  }
  // The source's joint checks (the columns of a text record, a batch of
  // channels too large), on the values these options give it.
  const auto loaded = registry.find("file_source");
  if (!loaded || loaded->info().check_params == nullptr) return {};
  std::map<std::string, std::string> values{{"path", record.path}, {"format", format}};
  values[text ? "columns" : "channels"] = text ? record.columns : channels;
  std::string why;
  try {
    why = loaded->info().check_params(Params("source", loaded->info().params, values));
  } catch (const std::exception& e) {
    why = e.what();
  }
  if (why.empty()) return why;
  return (text ? "--column " + record.columns : "--channels " + channels) + ": " + why;
}

void add_text_record_options(boost::program_options::options_description& description,
                             RecordOptions& record) {
  description.add_options()("delimiter", boost::program_options::value(&record.delimiter),
                            "text: auto (default), comma, semicolon, tab, space")(
      "skip-lines", boost::program_options::value(&record.skip_lines),
      "text: header lines to skip (default 0; with 0, a first line without any number is "
      "read as the column names, and the log says so)")(
      "header-line", boost::program_options::value(&record.header_line),
      "text: which of the skipped lines (from 1) names the columns, so that --column can "
      "take a name (default 0: none)");
}

}  // namespace driftflow::cli
