#pragma once
// Files a test writes and the results it reads back: whole text files,
// JSON results (identify.json, allan.json, ...) and CSV tables such as
// csv_sink output (a header line, then rows of numbers).
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace driftflow::testing {

// The whole file, "" when it cannot be read (a test then fails on what is
// missing rather than here).
std::string read_text(const std::filesystem::path& path);
void write_text(const std::filesystem::path& path, const std::string& text);
// One value a line, each written exactly (%.17g), after `header` when given.
void write_column(const std::filesystem::path& path, const std::vector<double>& values,
                  const std::string& header = "");

// Where a running graph writes NAME: in the staging folder of its output
// folder OUT (OUT/.staging-RUN/NAME, published into OUT when the run ends);
// OUT/.staging-/NAME, which does not exist, while there is none.
std::filesystem::path staged_path(const std::filesystem::path& out, const std::string& name);

// Throws std::runtime_error naming the file when it is absent or not JSON.
nlohmann::json read_json(const std::filesystem::path& path);

struct CsvFormat {
  char delimiter = ',';
  std::size_t header_lines = 1;  // the last of them names the columns
};

struct CsvTable {
  std::vector<std::string> header;
  // An empty field reads as NaN; a field that is not a number throws.
  std::vector<std::vector<double>> rows;

  std::vector<double> column(std::size_t index) const;  // 0-based; throws when a row is short
  std::vector<double> column(const std::string& name) const;
};

CsvTable read_csv(const std::filesystem::path& path, const CsvFormat& format = {});

// The value columns (after index, time_s) of a csv_sink file, row by row.
std::vector<std::vector<double>> read_sink_csv(const std::filesystem::path& path);

// index and value of each row of a one-channel csv_sink file.
struct SinkSample {
  std::uint64_t index;
  double value;
};
std::vector<SinkSample> read_sink_samples(const std::filesystem::path& path);

}  // namespace driftflow::testing
