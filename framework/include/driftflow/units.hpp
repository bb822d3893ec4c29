#pragma once
// Units of the samples a stream carries. A batch's unit is text ("m/s^2",
// or one per channel: "m/s^2,m/s^2,rad/s"); this header reads it. Ports
// declare the class of unit they accept (description.hpp) and validation
// refuses a graph whose streams carry another, before anything runs.
// Within a class a value converts by the defined factors (1 g is
// 9.80665 m/s^2 by definition, 1 deg is pi/180 rad with pi as a double).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace driftflow {

enum class UnitClass : std::uint8_t {
  kNone,           // the stream declares no unit
  kAcceleration,   // m/s^2, g, mg, ug
  kAngularRate,    // rad/s, mrad/s, deg/s, deg/h
  kDimensionless,  // 1
  kRaw,            // LSB, counts: not yet scaled to a physical unit
  kUnknown,        // text this table does not know
};

// A set of classes, for what a port accepts.
using UnitClasses = std::uint32_t;
constexpr UnitClasses unit_bit(UnitClass c) { return 1u << static_cast<unsigned>(c); }
inline constexpr UnitClasses kAnyUnit = ~0u;
inline constexpr UnitClasses kAccelerationUnits = unit_bit(UnitClass::kAcceleration);
inline constexpr UnitClasses kAngularRateUnits = unit_bit(UnitClass::kAngularRate);
inline constexpr UnitClasses kNoUnit = unit_bit(UnitClass::kNone);

// Standard gravity, the "g" of g, mg and ug: exact by definition (3rd CGPM, 1901).
inline constexpr double kStandardGravity = 9.80665;

struct UnitInfo {
  UnitClass unit_class = UnitClass::kNone;
  // value * si_numerator / si_denominator = the value in m/s^2 or rad/s
  // (kept as a fraction so that units of one family convert by one exact
  // ratio: g to mg is * 1000, not * 9.80665 / 0.00980665).
  double si_numerator = 1.0;
  double si_denominator = 1.0;
  double to_si() const { return si_numerator / si_denominator; }
};

// One unit ("mg", "deg/s"; spaces ignored, and the spellings m/s2, m s^-2,
// m/s**2, m/s², µg, °/s, dps). `g` is the gravity g, mg and ug stand for.
UnitInfo parse_unit(std::string_view text, double g = kStandardGravity);

// A stream's unit text split per channel, each trimmed: "m/s^2, rad/s" ->
// {"m/s^2", "rad/s"}; "" -> {}. One entry stands for every channel.
std::vector<std::string> split_units(std::string_view text);

// The unit of one channel of a stream ("rad/s" of "m/s^2,rad/s" for
// channel 1; a single unit is every channel's), and a stream's units
// without its first channel (a time column a node consumes).
std::string channel_unit(std::string_view text, std::size_t channel);
std::string without_first_channel(std::string_view text);

// Two unit texts name the same units channel by channel (a single unit
// stands for all channels of the other).
bool same_units(std::string_view a, std::string_view b);

// How a value in one unit is written in another of the same class: v_to =
// v_from * multiply / divide. A whole-number ratio (g -> mg, mg -> ug,
// deg/s -> deg/h) is a single exact factor, so the result is the correctly
// rounded product; otherwise (m/s^2 -> g, deg -> rad) a multiplication and
// a division by the defined constants. Empty when the classes differ or
// either is not a physical unit of the table.
struct UnitConversion {
  double multiply = 1.0;
  double divide = 1.0;
  double apply(double value) const { return value * multiply / divide; }
  double factor() const { return multiply / divide; }
};
std::optional<UnitConversion> unit_conversion(std::string_view from, std::string_view to,
                                              double g = kStandardGravity);

// "an acceleration (m/s^2, g, mg, ug)", "an acceleration (...) or an
// angular rate (...)": for messages that say what a port takes.
std::string describe_unit_classes(UnitClasses classes);
// "acceleration", "angular rate", "dimensionless", "raw counts", "no unit", "unknown".
const char* to_string(UnitClass unit_class);

// The first channel unit of `text` whose class is not in `accepted`
// ("" stands for a stream without a unit); empty when all are accepted.
std::optional<std::string> unit_not_accepted(std::string_view text, UnitClasses accepted);

// The unit of the table that text outside it differs from only by its
// case or a missing square (`G` -> `g`, `MG` -> `mg`, `m/s` -> `m/s^2`),
// for a warning: such text may be meant (gauss, a velocity), but more
// often it is a misspelling that nothing would convert. Empty for a unit
// of the table, or for text close to none of them.
std::optional<std::string> likely_meant_unit(std::string_view unit);

}  // namespace driftflow
