#pragma once
// What the verbs that analyse one recorded file (identify, allan) share:
// the file_source node they put in front of their graph, with the record's
// format from --format or the file's extension, the text-record options,
// and the check of an option against the node parameter it sets.
#include <boost/program_options.hpp>
#include <string>

#include "host/registry.hpp"

namespace driftflow::cli {

struct RecordOptions {
  std::string path;
  std::string format;         // csv, f32, f64; empty: from the extension (.f32, .f64, else csv)
  std::string columns = "1";  // text: file_source columns
  int channels = 1;           // binary: interleaved channels
  std::string delimiter = "auto";  // text: file_source delimiter
  int skip_lines = 0;              // text: file_source skip_lines
  int header_line = 0;             // text: file_source header_line (0: none)
};

// A verb's option that sets a parameter of a plugin of its graph, checked
// against that parameter's type and range before the graph is built, so
// that the error names the option (--max-p) instead of the line of a
// graph the user never wrote. "" when the value is fine, or when the
// plugin is not there (the graph then says so).
std::string option_problem(const Registry& registry, const std::string& option,
                           const std::string& plugin, const std::string& param,
                           const std::string& value);

// The record options checked against file_source's parameters (each, and
// its joint checks: a text record's columns), said of the option:
// "--column 0: parameter 'columns' (0): '0' is not a 1-based column
// number ...". "" when they are fine. Throws as record_format does.
std::string record_problem(const Registry& registry, const RecordOptions& record);

// The text-record options --delimiter, --skip-lines and --header-line,
// into `record`.
void add_text_record_options(boost::program_options::options_description& description,
                             RecordOptions& record);

// The record's format: `format` when given, else from the extension.
// Throws std::invalid_argument naming the option for a format that is none
// of csv, f32, f64, or --channels given with a text record.
std::string record_format(const RecordOptions& record);

// `param { ... }` lines of the file_source node for the record: path,
// format, and columns, delimiter and skip_lines (text) or channels (binary).
std::string record_params(const RecordOptions& record);

}  // namespace driftflow::cli
