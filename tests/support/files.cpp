#include "files.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace driftflow::testing {

namespace {

std::vector<std::string> split(const std::string& line, char delimiter) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  std::string field;
  while (std::getline(in, field, delimiter)) fields.push_back(field);
  return fields;
}

double number(const std::string& field, const std::filesystem::path& path, std::size_t line) {
  if (field.empty()) return std::numeric_limits<double>::quiet_NaN();
  char* end = nullptr;
  const double value = std::strtod(field.c_str(), &end);
  if (end == field.c_str() || *end != '\0') {
    throw std::runtime_error(path.string() + ":" + std::to_string(line) + ": '" + field +
                             "' is not a number");
  }
  return value;
}

}  // namespace

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

void write_column(const std::filesystem::path& path, const std::vector<double>& values,
                  const std::string& header) {
  std::string text = header.empty() ? "" : header + "\n";
  char line[40];
  for (double v : values) {
    std::snprintf(line, sizeof line, "%.17g\n", v);
    text += line;
  }
  write_text(path, text);
}

nlohmann::json read_json(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error(path.string() + ": " + e.what());
  }
}

std::vector<double> CsvTable::column(std::size_t index) const {
  std::vector<double> out;
  out.reserve(rows.size());
  for (const auto& row : rows) out.push_back(row.at(index));
  return out;
}

std::vector<double> CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return column(i);
  }
  throw std::runtime_error("no column '" + name + "'");
}

CsvTable read_csv(const std::filesystem::path& path, const CsvFormat& format) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot open");
  CsvTable table;
  std::string line;
  std::size_t line_number = 0;
  for (std::size_t i = 0; i < format.header_lines && std::getline(in, line); ++i) {
    ++line_number;
    table.header = split(line, format.delimiter);
  }
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<double> row;
    for (const auto& field : split(line, format.delimiter)) {
      row.push_back(number(field, path, line_number));
    }
    table.rows.push_back(std::move(row));
  }
  return table;
}

std::vector<std::vector<double>> read_sink_csv(const std::filesystem::path& path) {
  // A sink that never ran leaves no file: no rows, for the test to say so.
  if (!std::filesystem::exists(path)) return {};
  auto rows = read_csv(path).rows;
  for (auto& row : rows) row.erase(row.begin(), row.begin() + std::min<std::size_t>(2, row.size()));
  return rows;
}

std::vector<SinkSample> read_sink_samples(const std::filesystem::path& path) {
  std::vector<SinkSample> out;
  if (!std::filesystem::exists(path)) return out;
  for (const auto& row : read_csv(path).rows) {
    // csv_sink writes the index as an integer; it parses exactly either way.
    out.push_back({static_cast<std::uint64_t>(row.at(0)), row.at(2)});
  }
  return out;
}

std::filesystem::path staged_path(const std::filesystem::path& out, const std::string& name) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(out, ec)) {
    // The folder, not its lock file (.staging-RUN.lock) beside it.
    if (entry.path().filename().string().rfind(".staging-", 0) == 0 && entry.is_directory(ec)) {
      return entry.path() / name;
    }
  }
  return out / ".staging-" / name;
}

}  // namespace driftflow::testing
