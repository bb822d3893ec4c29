#pragma once
// Text of the sink's CSV files (allan.csv, allan_noise.csv): numbers that
// read back as the same double and fields quoted as RFC 4180 asks.
#include <string>

namespace allan {

// Shortest text that reads back as the same double (0.01, not
// 0.01000000000000000021); "inf" / "nan" for those.
std::string shortest(double v);

// The field as is, or quoted (quotes doubled) when it holds a comma, quote
// or line break.
std::string csv_field(const std::string& s);

}  // namespace allan
