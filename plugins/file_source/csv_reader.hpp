#pragma once
// Streaming reader of delimiter-separated numeric text: selected columns of
// each data row become one multi-channel sample. Knows nothing of graphs.
#include <cstddef>
#include <cstdint>
#include <istream>
#include <string>
#include <vector>

namespace driftflow::file_source {

struct CsvOptions {
  char delimiter = 0;                // 0: detect from the first data line (; , tab, spaces)
  std::size_t skip_lines = 0;        // header lines before the data
  std::size_t header_line = 0;       // 1-based line holding column names; 0: none
  std::vector<std::string> columns;  // 1-based indices or header names; empty: column 1
  bool skip_malformed = false;       // false: a malformed row is an error
  std::ptrdiff_t time_column = -1;   // 0-based field index of a time column, -1: none
  // With skip_lines 0: a first line in which no field is a number is taken
  // as the header (column names), as spreadsheet tools do.
  bool auto_header = true;
};

// Where a reader stands, for checkpoints: CsvReader::seek() on a reader of
// the same text and options makes it go on exactly as this one would.
struct CsvPosition {
  std::uint64_t offset = 0;  // bytes of the input consumed
  std::size_t line = 0;
  std::size_t malformed = 0;
  char delimiter = 0;
  bool started = false;  // the first data line (and the header) is behind
  std::vector<std::size_t> column_index;
  std::string header_text;
};

struct CsvRow {
  std::size_t line = 0;
  double time = 0;  // only when a time column is configured
};

class CsvReader {
 public:
  // `name` is used in error messages ("name:line: ...").
  CsvReader(std::istream& in, std::string name, CsvOptions options);

  // Appends up to `max_rows` samples (channels() values each) to `values`;
  // returns the number appended, 0 at end of input. Throws std::runtime_error
  // "name:line: reason" on a malformed row unless skip_malformed is set.
  std::size_t read(std::size_t max_rows, std::vector<double>& values,
                   std::vector<CsvRow>* rows = nullptr);

  std::size_t channels() const { return column_index_.size(); }
  std::size_t malformed_rows() const { return malformed_; }
  // The line taken as the column names by auto_header (0: none), and its
  // text as a message shows it (control bytes escaped, at most 40 bytes).
  std::size_t guessed_header_line() const { return guessed_header_line_; }
  const std::string& guessed_header() const { return guessed_header_; }
  std::size_t line() const { return line_; }
  char delimiter() const { return delimiter_; }

  CsvPosition position() const;
  // Seeks the input to `position.offset` (throws std::runtime_error naming
  // the input when it cannot) and takes up the rest of the position.
  void seek(const CsvPosition& position);

 private:
  bool next_data_line(std::string& text);
  void strip_byte_order_mark(std::string& text) const;
  bool is_header(const std::string& text) const;
  void split(const std::string& text, std::vector<std::string>& fields) const;
  void resolve_columns(const std::vector<std::string>& header);
  std::string where() const;

  std::istream& in_;
  std::string name_;
  CsvOptions options_;
  char delimiter_ = 0;
  std::uint64_t offset_ = 0;  // bytes consumed, line ends included
  std::size_t line_ = 0;
  std::size_t malformed_ = 0;
  std::vector<std::size_t> column_index_;  // 0-based
  std::string header_text_;
  std::vector<std::string> header_;
  std::vector<std::string> fields_;  // reused per row
  std::size_t guessed_header_line_ = 0;
  std::string guessed_header_;
  std::string text_;
  bool started_ = false;
};

}  // namespace driftflow::file_source
