#pragma once
// Text that plugins and the host write for people and for other programs:
// numbers that read back as the same double, CSV fields quoted as RFC 4180
// asks, and input shown in messages. Header-only: nothing here crosses the
// plugin ABI.
#include <charconv>
#include <cstddef>
#include <string>
#include <string_view>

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

// Which bytes printable() writes as \xNN.
enum class Escaped {
  kControl,   // below 0x20 and 0x7f: a NUL would end the message there
  kNonAscii,  // those and every byte from 0x80 (names that must be ASCII)
};

// Input as an error message shows it: the bytes `escaped` as \xNN, and at
// most `max_bytes` of it, then "... (N bytes)" (a line of millions of
// digits is not copied whole).
inline std::string printable(std::string_view text, Escaped escaped = Escaped::kControl,
                             std::size_t max_bytes = std::string_view::npos) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < text.size() && i < max_bytes; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    const bool escape = c < 0x20 || c == 0x7f || (escaped == Escaped::kNonAscii && c >= 0x80);
    if (escape) {
      out += {'\\', 'x', kHex[c >> 4], kHex[c & 15]};
    } else {
      out += static_cast<char>(c);
    }
  }
  if (text.size() > max_bytes) out += "... (" + std::to_string(text.size()) + " bytes)";
  return out;
}

}  // namespace driftflow
