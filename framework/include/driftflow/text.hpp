#pragma once
// Text that plugins and the host write for people and for other programs:
// numbers that read back as the same double, and CSV fields quoted as RFC
// 4180 asks. Header-only: nothing here crosses the plugin ABI.
#include <charconv>
#include <string>

namespace driftflow {

// Shortest text that reads back as the same double (0.01, not
// 0.01000000000000000021; 1/3 in full, where std::to_string gives 0.333333
// and 1e-7 gives 0.000000); "inf" / "nan" for those.
inline std::string shortest_text(double value) {
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, value).ptr;
  return std::string(text, end);
}

// The field as is, or quoted (quotes doubled) when it holds a comma, a quote
// or a line break.
inline std::string csv_field(const std::string& field) {
  if (field.find_first_of(",\"\n\r") == std::string::npos) return field;
  std::string quoted = "\"";
  for (char c : field) {
    quoted += c;
    if (c == '"') quoted += '"';
  }
  return quoted + "\"";
}

}  // namespace driftflow
