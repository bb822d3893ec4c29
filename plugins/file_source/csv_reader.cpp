#include "csv_reader.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <driftflow/text.hpp>
#include <stdexcept>
#include <string_view>

namespace driftflow::file_source {
namespace {

// std::errc() when the whole field (blanks around it, a leading '+') is a
// number; result_out_of_range when it is one beyond a double's range
// (1e400), invalid_argument otherwise.
std::errc read_number(const std::string& field, double& value) {
  const char* begin = field.data();
  const char* end = begin + field.size();
  while (begin < end && (*begin == ' ' || *begin == '\t')) ++begin;
  while (end > begin && (end[-1] == ' ' || end[-1] == '\t')) --end;
  if (begin < end && *begin == '+') ++begin;
  if (begin == end) return std::errc::invalid_argument;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  return ptr == end ? ec : std::errc::invalid_argument;
}

bool parse_number(const std::string& field, double& value) {
  return read_number(field, value) == std::errc();
}

// A field as an error message shows it: control bytes escaped, at most
// 40 bytes.
std::string shown(const std::string& field) { return printable(field, Escaped::kControl, 40); }

bool is_blank(const std::string& text) {
  return std::all_of(text.begin(), text.end(), [](char c) { return c == ' ' || c == '\t'; });
}

}  // namespace

namespace {

// A field made only of what numbers are written with ("1.5.3", "1e", "-",
// "0x10") is a malformed sample, not a column name: a first line holding
// one is data, and its error names the line.
bool looks_like_a_number(const std::string& field) {
  const auto first = field.find_first_not_of(" \t");
  if (first == std::string::npos) return false;
  const auto last = field.find_last_not_of(" \t");
  const std::string_view text(field.data() + first, last - first + 1);
  const bool hex = text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X');
  const std::string_view allowed = hex ? "0123456789abcdefABCDEFxX" : "0123456789.eE+-";
  const bool starts_as_number = std::isdigit(static_cast<unsigned char>(text[0])) ||
                                text[0] == '.' || text[0] == '+' || text[0] == '-';
  return starts_as_number && text.find_first_not_of(allowed) == std::string_view::npos;
}

}  // namespace

bool CsvReader::is_header(const std::string& text) const {
  std::vector<std::string> fields;
  split(text, fields);
  double ignored = 0;
  return !fields.empty() && std::none_of(fields.begin(), fields.end(), [&](const std::string& f) {
    return parse_number(f, ignored) || looks_like_a_number(f);
  });
}

CsvReader::CsvReader(std::istream& in, std::string name, CsvOptions options)
    : in_(in),
      name_(std::move(name)),
      options_(std::move(options)),
      delimiter_(options_.delimiter) {
  if (options_.header_line > options_.skip_lines) {
    throw std::invalid_argument(name_ + ": header_line " + std::to_string(options_.header_line) +
                                " must be one of the skipped lines (skip_lines " +
                                std::to_string(options_.skip_lines) + ")");
  }
}

// Spreadsheet tools on Windows start UTF-8 text with a byte-order mark; left
// in place it makes the first number (or the first header name) unreadable.
// UTF-16 text would read as numbers interleaved with NUL bytes: refused.
void CsvReader::strip_byte_order_mark(std::string& text) const {
  if (text.starts_with("\xEF\xBB\xBF")) {
    text.erase(0, 3);
    return;
  }
  if (text.starts_with("\xFF\xFE") || text.starts_with("\xFE\xFF")) {
    throw std::runtime_error(where() + "the file is UTF-16 text (byte-order mark " +
                             (text[0] == '\xFF' ? "FF FE" : "FE FF") +
                             "); save it as UTF-8 or ASCII text");
  }
}

std::string CsvReader::where() const { return name_ + ":" + std::to_string(line_) + ": "; }

bool CsvReader::next_data_line(std::string& text) {
  while (std::getline(in_, text)) {
    // Counted as read, before the line end and a byte-order mark go: a
    // last line without a line end (eof) has one byte less.
    offset_ += text.size() + (in_.eof() ? 0 : 1);
    ++line_;
    if (!text.empty() && text.back() == '\r') text.pop_back();  // CRLF files
    if (line_ == 1) strip_byte_order_mark(text);
    if (line_ <= options_.skip_lines) {
      if (line_ == options_.header_line) header_text_ = text;
      continue;
    }
    if (is_blank(text)) continue;
    return true;
  }
  return false;
}

CsvPosition CsvReader::position() const {
  return {offset_, line_, malformed_, delimiter_, started_, column_index_, header_text_};
}

void CsvReader::seek(const CsvPosition& position) {
  in_.clear();
  in_.seekg(static_cast<std::streamoff>(position.offset));
  if (!in_) {
    throw std::runtime_error(name_ + ": cannot seek to byte " + std::to_string(position.offset));
  }
  offset_ = position.offset;
  line_ = position.line;
  malformed_ = position.malformed;
  delimiter_ = position.delimiter;
  started_ = position.started;
  column_index_ = position.column_index;
  header_text_ = position.header_text;
  header_.clear();  // split from header_text_ when the data starts
}

void CsvReader::split(const std::string& text, std::vector<std::string>& fields) const {
  fields.clear();
  if (delimiter_ == ' ') {  // runs of blanks separate fields
    std::size_t i = 0;
    while (i < text.size()) {
      while (i < text.size() && (text[i] == ' ' || text[i] == '\t')) ++i;
      std::size_t j = i;
      while (j < text.size() && text[j] != ' ' && text[j] != '\t') ++j;
      if (j > i) fields.emplace_back(text, i, j - i);
      i = j;
    }
    return;
  }
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = text.find(delimiter_, start);
    fields.emplace_back(text, start, end == std::string::npos ? std::string::npos : end - start);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  // A trailing delimiter ("1;2;3;") adds no field.
  while (!fields.empty() && is_blank(fields.back())) fields.pop_back();
}

void CsvReader::resolve_columns(const std::vector<std::string>& header) {
  std::vector<std::string> columns = options_.columns;
  if (columns.empty()) columns.push_back("1");
  for (const auto& column : columns) {
    double number = 0;
    if (parse_number(column, number)) {
      if (number < 1 || number != std::floor(number)) {
        throw std::runtime_error(name_ + ": column '" + column +
                                 "' is not a 1-based column number");
      }
      column_index_.push_back(static_cast<std::size_t>(number) - 1);
      continue;
    }
    const auto it = std::find(header.begin(), header.end(), column);
    if (it == header.end()) {
      std::string names;
      for (const auto& h : header) names += (names.empty() ? "" : ", ") + h;
      throw std::runtime_error(
          name_ + ": no column named '" + column + "'" +
          (header.empty() ? " (no header_line given)"
                          : " in header line " +
                                std::to_string(guessed_header_line_ > 0 ? guessed_header_line_
                                                                        : options_.header_line) +
                                " (" + names + ")"));
    }
    // A name the header holds twice (the shared IMU records name X, Y, Z
    // once per sensor) would silently pick the first: refused, with the
    // numbers to give instead.
    if (std::count(it, header.end(), column) > 1) {
      std::vector<std::string> numbers;
      for (auto at = it; at != header.end(); at = std::find(at + 1, header.end(), column))
        numbers.push_back(std::to_string(at - header.begin() + 1));
      std::string listed;
      for (std::size_t i = 0; i < numbers.size(); ++i)
        listed += (i == 0 ? "" : i + 1 == numbers.size() ? " and " : ", ") + numbers[i];
      throw std::runtime_error(
          name_ + ": column name '" + column + "' is in header line " +
          std::to_string(guessed_header_line_ > 0 ? guessed_header_line_ : options_.header_line) +
          " more than once (columns " + listed + "); give the column's number");
    }
    column_index_.push_back(static_cast<std::size_t>(it - header.begin()));
  }
}

std::size_t CsvReader::read(std::size_t max_rows, std::vector<double>& values,
                            std::vector<CsvRow>* rows) {
  std::size_t count = 0;
  while (count < max_rows && next_data_line(text_)) {
    if (!started_) {
      if (delimiter_ == 0) {
        delimiter_ = text_.find(';') != std::string::npos    ? ';'
                     : text_.find(',') != std::string::npos  ? ','
                     : text_.find('\t') != std::string::npos ? '\t'
                                                             : ' ';
      }
      // The header is split only now, with the delimiter of the data.
      if (!header_text_.empty()) split(header_text_, header_);
      started_ = true;
      if (options_.skip_lines == 0 && options_.auto_header && is_header(text_)) {
        split(text_, header_);  // a first line without any number names the columns
        guessed_header_line_ = line_;
        guessed_header_ = shown(text_);
        resolve_columns(header_);
        continue;
      }
      resolve_columns(header_);
    }
    split(text_, fields_);
    std::string problem;
    const std::size_t before = values.size();
    for (std::size_t index : column_index_) {
      double value = 0;
      if (index >= fields_.size()) {
        problem = "expected at least " + std::to_string(index + 1) + " fields, got " +
                  std::to_string(fields_.size());
        break;
      }
      if (const std::errc ec = read_number(fields_[index], value); ec != std::errc()) {
        problem = "field " + std::to_string(index + 1) + " '" + shown(fields_[index]) +
                  (ec == std::errc::result_out_of_range ? "' is beyond the range of a double"
                                                        : "' is not a number");
        break;
      }
      if (!std::isfinite(value)) {
        problem =
            "field " + std::to_string(index + 1) + " is not finite (" + shown(fields_[index]) + ")";
        break;
      }
      values.push_back(value);
    }
    CsvRow row{line_, 0};
    if (problem.empty() && options_.time_column >= 0) {
      const auto t = static_cast<std::size_t>(options_.time_column);
      if (t >= fields_.size() || !parse_number(fields_[t], row.time) || !std::isfinite(row.time)) {
        problem = "time field " + std::to_string(t + 1) + " is missing or not a number";
      }
    }
    if (!problem.empty()) {
      values.resize(before);
      if (!options_.skip_malformed) throw std::runtime_error(where() + problem);
      ++malformed_;
      continue;
    }
    if (rows != nullptr) rows->push_back(row);
    ++count;
  }
  return count;
}

}  // namespace driftflow::file_source
