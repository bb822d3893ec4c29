#pragma once
// Text framing: one sample per line, fields separated by a delimiter.
//   "-0.012,0.034,-9.807\r\n"
// Lines end with CR, LF or CRLF (any of them ends a line; empty lines are
// ignored, so CRLF is one line end). Selected fields are parsed with
// std::from_chars (no locale), multiplied by a scale and handed on.
// A line is malformed (counted, dropped, never half-used) when a selected
// field is missing, empty, not a finite number, when the field count
// differs from the first good line (a merged or truncated line), or when
// the line exceeds max_line_length.
#include <string>
#include <vector>

#include "frame_parser.hpp"

namespace serial {

struct TextFramingConfig {
  char delimiter = ',';  // ',', ';', '\t' or ' ' (runs of spaces are one separator)
  std::vector<std::size_t> columns = {0};     // 0-based field indices, in output order
  std::vector<double> scale = {1.0};          // one for all columns, or one per column
  std::optional<std::size_t> counter_column;  // 0-based field holding a frame counter
  unsigned counter_bits = 32;                 // width of that counter (wraps at 2^bits)
  bool header = false;                        // first non-empty line is a header
  bool strict_field_count = true;
  std::size_t max_line_length = 1024;
  // Drop everything up to the first line end: set for a live device, where
  // the first bytes after opening are usually the tail of a line.
  bool start_mid_line = false;
};

// Throws std::invalid_argument naming the setting when the config is unusable.
void validate(const TextFramingConfig& config);

class TextFramer final : public FrameParser {
 public:
  explicit TextFramer(TextFramingConfig config);
  // After reset_partial() the next bytes are treated as the middle of a line.

  void feed(std::span<const std::uint8_t> chunk, FrameSink& sink) override;
  void finish(FrameSink& sink) override;
  void reset_partial() override;
  std::size_t channels() const override { return config_.columns.size(); }
  unsigned counter_bits() const override {
    return config_.counter_column ? config_.counter_bits : 0;
  }
  const ParseStats& stats() const override { return stats_; }
  void restore_stats(const ParseStats& stats) override { stats_ = stats; }
  // The header line, once seen (empty otherwise).
  const std::string& header_line() const { return header_line_; }

 private:
  void end_line(FrameSink& sink);
  bool parse_line(std::string_view line);

  TextFramingConfig config_;
  std::vector<double> scale_;  // expanded to one per column
  std::string line_;           // the line being assembled (capacity max_line_length)
  bool overflow_ = false;      // current line exceeded max_line_length
  bool skip_to_line_end_;      // discarding the tail of a line seen mid-way
  ParseStats stats_;
  bool header_pending_;
  std::string header_line_;
  std::size_t expected_fields_ = 0;  // learnt from the first good line
  std::size_t max_wanted_field_ = 0;
  std::vector<double> values_;
  std::vector<std::string_view> fields_;
  std::optional<std::uint64_t> counter_;
};

}  // namespace serial
