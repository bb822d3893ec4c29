#pragma once
// A double-quoted string literal with quote, backslash and line break
// escaped (\" \\ \n): what protobuf text format reads as the same string
// and Graphviz shows with its line breaks.
#include <string>

namespace driftflow {

inline std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + '"';
}

}  // namespace driftflow
