#include "driftflow/units.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <numbers>

namespace driftflow {
namespace {

std::string without_spaces(std::string_view text) {
  std::string out;
  for (char c : text) {
    if (c != ' ' && c != '\t') out += c;
  }
  return out;
}

std::string trimmed(std::string_view text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t");
  return std::string(text.substr(first, last - first + 1));
}

struct Spelling {
  std::string_view text;
  UnitClass unit_class;
  // The factor to SI as numerator / denominator; a numerator of 0 stands
  // for the gravity the caller gives.
  double numerator;
  double denominator;
};

constexpr double kGravity = 0.0;
constexpr double kPi = std::numbers::pi;

// Spellings are compared without spaces. µ is U+00B5 (micro sign) or
// U+03BC (Greek mu), ° is U+00B0, ² is U+00B2.
constexpr std::array kSpellings{
    Spelling{"m/s^2", UnitClass::kAcceleration, 1.0, 1.0},
    Spelling{"m/s2", UnitClass::kAcceleration, 1.0, 1.0},
    Spelling{"ms^-2", UnitClass::kAcceleration, 1.0, 1.0},
    Spelling{"m*s^-2", UnitClass::kAcceleration, 1.0, 1.0},
    Spelling{"m/s**2", UnitClass::kAcceleration, 1.0, 1.0},
    Spelling{"m/s\xC2\xB2", UnitClass::kAcceleration, 1.0, 1.0},
    Spelling{"g", UnitClass::kAcceleration, kGravity, 1.0},
    Spelling{"mg", UnitClass::kAcceleration, kGravity, 1e3},
    Spelling{"ug", UnitClass::kAcceleration, kGravity, 1e6},
    Spelling{"\xC2\xB5g", UnitClass::kAcceleration, kGravity, 1e6},
    Spelling{"\xCE\xBCg", UnitClass::kAcceleration, kGravity, 1e6},
    Spelling{"rad/s", UnitClass::kAngularRate, 1.0, 1.0},
    Spelling{"mrad/s", UnitClass::kAngularRate, 1.0, 1e3},
    Spelling{"deg/s", UnitClass::kAngularRate, kPi, 180.0},
    Spelling{"\xC2\xB0/s", UnitClass::kAngularRate, kPi, 180.0},
    Spelling{"dps", UnitClass::kAngularRate, kPi, 180.0},
    Spelling{"deg/h", UnitClass::kAngularRate, kPi, 180.0 * 3600.0},
    Spelling{"\xC2\xB0/h", UnitClass::kAngularRate, kPi, 180.0 * 3600.0},
    Spelling{"1", UnitClass::kDimensionless, 1.0, 1.0},
    Spelling{"LSB", UnitClass::kRaw, 1.0, 1.0},
    Spelling{"lsb", UnitClass::kRaw, 1.0, 1.0},
    Spelling{"counts", UnitClass::kRaw, 1.0, 1.0},
    Spelling{"raw", UnitClass::kRaw, 1.0, 1.0},
};

struct ClassText {
  UnitClass unit_class;
  const char* phrase;  // what a port that takes it expects
};
constexpr std::array kClassPhrases{
    ClassText{UnitClass::kAcceleration, "an acceleration (m/s^2, g, mg, ug)"},
    ClassText{UnitClass::kAngularRate, "an angular rate (rad/s, mrad/s, deg/s, deg/h)"},
    ClassText{UnitClass::kDimensionless, "a dimensionless value (1)"},
    ClassText{UnitClass::kRaw, "raw counts (LSB, counts)"},
    ClassText{UnitClass::kUnknown, "any unit"},
    ClassText{UnitClass::kNone, "no unit"},
};

}  // namespace

UnitInfo parse_unit(std::string_view text, double g) {
  const std::string u = without_spaces(text);
  if (u.empty()) return {};
  for (const auto& s : kSpellings) {
    if (s.text == u) {
      return {s.unit_class, s.numerator == kGravity ? g : s.numerator, s.denominator};
    }
  }
  return {UnitClass::kUnknown, 1.0, 1.0};
}

std::vector<std::string> split_units(std::string_view text) {
  std::vector<std::string> out;
  if (trimmed(text).empty()) return out;
  std::size_t start = 0;
  while (true) {
    const auto comma = text.find(',', start);
    out.push_back(trimmed(text.substr(start, comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

namespace {

// Two spellings of one unit of the table (m/s2, m/s^2) are one unit; text
// outside it (and raw counts, whose spellings need not mean the same
// scale) compares as text, spaces aside.
bool same_unit(const std::string& a, const std::string& b) {
  const UnitInfo ua = parse_unit(a);
  const UnitInfo ub = parse_unit(b);
  const bool physical = ua.unit_class == UnitClass::kAcceleration ||
                        ua.unit_class == UnitClass::kAngularRate ||
                        ua.unit_class == UnitClass::kDimensionless;
  if (physical) {
    return ua.unit_class == ub.unit_class && ua.si_numerator == ub.si_numerator &&
           ua.si_denominator == ub.si_denominator;
  }
  return without_spaces(a) == without_spaces(b);
}

}  // namespace

bool same_units(std::string_view a, std::string_view b) {
  const auto ua = split_units(a);
  const auto ub = split_units(b);
  if (ua.empty() || ub.empty()) return ua.empty() && ub.empty();
  if (ua.size() != ub.size() && ua.size() != 1 && ub.size() != 1) return false;
  // A single unit stands for every channel of the other.
  const std::size_t n = std::max(ua.size(), ub.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (!same_unit(ua[ua.size() == 1 ? 0 : i], ub[ub.size() == 1 ? 0 : i])) return false;
  }
  return true;
}

std::string channel_unit(std::string_view text, std::size_t channel) {
  const auto units = split_units(text);
  if (units.empty()) return {};
  if (units.size() == 1) return units.front();
  return channel < units.size() ? units[channel] : std::string();
}

std::string without_first_channel(std::string_view text) {
  const auto units = split_units(text);
  if (units.size() <= 1) return units.empty() ? std::string() : units.front();
  std::string out;
  for (std::size_t i = 1; i < units.size(); ++i) out += (i > 1 ? "," : "") + units[i];
  return out;
}

std::optional<UnitConversion> unit_conversion(std::string_view from, std::string_view to,
                                              double g) {
  const UnitInfo a = parse_unit(from, g);
  const UnitInfo b = parse_unit(to, g);
  const bool physical =
      a.unit_class == UnitClass::kAcceleration || a.unit_class == UnitClass::kAngularRate;
  if (!physical || a.unit_class != b.unit_class) return std::nullopt;
  // v_to = v_from * (a.num / a.den) / (b.num / b.den); equal numerators or
  // denominators cancel, so g -> mg is one exact * 1000.
  UnitConversion c;
  const bool same_numerator = a.si_numerator == b.si_numerator;
  const bool same_denominator = a.si_denominator == b.si_denominator;
  c.multiply =
      (same_numerator ? 1.0 : a.si_numerator) * (same_denominator ? 1.0 : b.si_denominator);
  c.divide = (same_denominator ? 1.0 : a.si_denominator) * (same_numerator ? 1.0 : b.si_numerator);
  // A whole-number ratio (mg -> ug is 1e6 / 1e3, deg/s -> deg/h is 648000 /
  // 180) is one multiplication or division by it: one rounding, no
  // intermediate overflow.
  const auto whole = [](double x) { return x >= 1.0 && x < 9.0e15 && std::floor(x) == x; };
  const double up = c.multiply / c.divide;
  const double down = c.divide / c.multiply;
  if (whole(up) && up * c.divide == c.multiply) {
    c = {up, 1.0};
  } else if (whole(down) && down * c.multiply == c.divide) {
    c = {1.0, down};
  }
  return c;
}

std::string describe_unit_classes(UnitClasses classes) {
  // Everything but raw counts: what an analysis of any scaled quantity takes.
  if ((classes & unit_bit(UnitClass::kUnknown)) && !(classes & unit_bit(UnitClass::kRaw))) {
    return "values in a physical unit, not raw counts (LSB, counts)";
  }
  std::string out;
  for (const auto& c : kClassPhrases) {
    if (c.unit_class == UnitClass::kNone || !(classes & unit_bit(c.unit_class))) continue;
    if (c.unit_class == UnitClass::kUnknown) continue;
    out += (out.empty() ? "" : " or ") + std::string(c.phrase);
  }
  if (out.empty()) return "no unit";
  if (classes & kNoUnit) out += ", or no unit";
  return out;
}

const char* to_string(UnitClass unit_class) {
  switch (unit_class) {
    case UnitClass::kNone:
      return "no unit";
    case UnitClass::kAcceleration:
      return "acceleration";
    case UnitClass::kAngularRate:
      return "angular rate";
    case UnitClass::kDimensionless:
      return "dimensionless";
    case UnitClass::kRaw:
      return "raw counts";
    case UnitClass::kUnknown:
      break;
  }
  return "unknown";
}

std::optional<std::string> unit_not_accepted(std::string_view text, UnitClasses accepted) {
  auto units = split_units(text);
  if (units.empty()) units.emplace_back();
  for (const auto& u : units) {
    if (!(accepted & unit_bit(parse_unit(u).unit_class))) return u;
  }
  return std::nullopt;
}

std::optional<std::string> likely_meant_unit(std::string_view unit) {
  if (parse_unit(unit).unit_class != UnitClass::kUnknown) return std::nullopt;
  std::string lower(unit);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const std::string& guess : {lower, lower + "^2"}) {
    if (parse_unit(guess).unit_class != UnitClass::kUnknown) return guess;
  }
  return std::nullopt;
}

}  // namespace driftflow
