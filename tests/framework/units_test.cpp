// The unit table against the definitions it encodes: 1 g = 9.80665 m/s^2
// exactly (3rd CGPM, 1901), mg and ug its decimal parts, 1 deg = pi/180 rad
// (pi as a double), 1 h = 3600 s. A whole-number ratio converts as one
// factor; the others as one multiplication and one division.
#include "driftflow/units.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace driftflow {
namespace {

TEST(Units, ClassesOfTheSpellings) {
  EXPECT_EQ(parse_unit("m/s^2").unit_class, UnitClass::kAcceleration);
  EXPECT_EQ(parse_unit("m / s^2").unit_class, UnitClass::kAcceleration);
  EXPECT_EQ(parse_unit("m/s\xC2\xB2").unit_class, UnitClass::kAcceleration);
  EXPECT_EQ(parse_unit("\xC2\xB5g").unit_class, UnitClass::kAcceleration);
  EXPECT_EQ(parse_unit("deg/h").unit_class, UnitClass::kAngularRate);
  EXPECT_EQ(parse_unit("dps").unit_class, UnitClass::kAngularRate);
  EXPECT_EQ(parse_unit("1").unit_class, UnitClass::kDimensionless);
  EXPECT_EQ(parse_unit("LSB").unit_class, UnitClass::kRaw);
  EXPECT_EQ(parse_unit("").unit_class, UnitClass::kNone);
  EXPECT_EQ(parse_unit("  ").unit_class, UnitClass::kNone);
  EXPECT_EQ(parse_unit("m/s").unit_class, UnitClass::kUnknown);
  EXPECT_EQ(parse_unit("G").unit_class, UnitClass::kUnknown);  // not the gravity g
}

TEST(Units, FactorsAreTheDefinitions) {
  EXPECT_EQ(unit_conversion("g", "m/s^2")->apply(1.0), 9.80665);
  EXPECT_EQ(unit_conversion("g", "mg")->apply(1.0), 1000.0);
  EXPECT_EQ(unit_conversion("mg", "ug")->apply(1.0), 1000.0);
  EXPECT_EQ(unit_conversion("ug", "g")->apply(1e6), 1.0);
  EXPECT_EQ(unit_conversion("mg", "g")->apply(1.0), 1e-3);  // 1 / 1000, correctly rounded
  // m/s^2 -> g divides by 9.80665 once: the correctly rounded quotient.
  EXPECT_EQ(unit_conversion("m/s^2", "g")->apply(9.80665), 1.0);
  EXPECT_EQ(unit_conversion("m/s^2", "g")->apply(1.0), 1.0 / 9.80665);
  EXPECT_EQ(unit_conversion("m/s^2", "mg")->apply(1.0), 1000.0 / 9.80665);
  EXPECT_DOUBLE_EQ(unit_conversion("mg", "m/s^2")->apply(1000.0), 9.80665);
  EXPECT_EQ(unit_conversion("deg/s", "rad/s")->apply(180.0), std::numbers::pi);
  EXPECT_EQ(unit_conversion("deg/h", "deg/s")->apply(3600.0), 1.0);
  EXPECT_EQ(unit_conversion("rad/s", "mrad/s")->apply(1.0), 1000.0);
  EXPECT_EQ(unit_conversion("m/s^2", "m/s2")->apply(0.1), 0.1);  // two spellings, one unit
}

// A whole-number ratio is one factor: the result is the correctly rounded
// product, where a multiply-then-divide rounded twice (1.025 mg came out
// as 1024.9999999999998 ug) or overflowed in between (1e303 mg).
TEST(Units, WholeNumberRatiosAreOneCorrectlyRoundedFactor) {
  EXPECT_EQ(unit_conversion("mg", "ug")->multiply, 1000.0);
  EXPECT_EQ(unit_conversion("mg", "ug")->divide, 1.0);
  EXPECT_EQ(unit_conversion("mg", "ug")->apply(1.025), 1025.0);
  EXPECT_EQ(unit_conversion("deg/s", "deg/h")->apply(0.17), 612.0);
  EXPECT_EQ(unit_conversion("deg/h", "deg/s")->divide, 3600.0);
  EXPECT_EQ(unit_conversion("mg", "ug")->apply(1e303), 1e306);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> value(-1e3, 1e3);
  for (int i = 0; i < 10000; ++i) {
    const double v = value(rng);
    EXPECT_EQ(unit_conversion("g", "mg")->apply(v), v * 1000.0);
    EXPECT_EQ(unit_conversion("mg", "g")->apply(v), v / 1000.0);
    EXPECT_EQ(unit_conversion("deg/s", "deg/h")->apply(v), v * 3600.0);
  }
}

TEST(Units, ConversionsRoundTripWithinAnUlp) {
  // Each conversion is at most one multiplication and one division by the
  // defined constants, so a round trip is off by rounding only.
  std::mt19937_64 rng(18);
  std::uniform_real_distribution<double> value(-20.0, 20.0);
  const auto ulp = [](double v) { return std::abs(std::nextafter(v, 2 * v) - v); };
  for (int i = 0; i < 10000; ++i) {
    const double v = value(rng);
    for (const auto& [a, b] : {std::pair{"g", "mg"},
                               {"g", "m/s^2"},
                               {"mg", "m/s^2"},
                               {"deg/s", "rad/s"},
                               {"deg/h", "rad/s"}}) {
      const double back = unit_conversion(b, a)->apply(unit_conversion(a, b)->apply(v));
      EXPECT_LE(std::abs(back - v), 2 * ulp(v)) << a << " " << b << " " << v;
    }
  }
}

TEST(Units, NoConversionAcrossClassesOrForNonPhysicalUnits) {
  EXPECT_FALSE(unit_conversion("g", "rad/s"));
  EXPECT_FALSE(unit_conversion("LSB", "m/s^2"));
  EXPECT_FALSE(unit_conversion("", "m/s^2"));
  EXPECT_FALSE(unit_conversion("m/s^2", "furlong"));
  EXPECT_FALSE(unit_conversion("1", "1"));
}

TEST(Units, ACustomGravityScalesTheGravityUnitsOnly) {
  EXPECT_EQ(parse_unit("g", 9.81).to_si(), 9.81);
  EXPECT_EQ(parse_unit("mg", 9.81).to_si(), 9.81 / 1000.0);
  EXPECT_EQ(parse_unit("m/s^2", 9.81).to_si(), 1.0);
}

TEST(Units, PerChannelLists) {
  EXPECT_EQ(split_units(" m/s^2 ,rad/s"), (std::vector<std::string>{"m/s^2", "rad/s"}));
  EXPECT_TRUE(split_units("").empty());
  EXPECT_TRUE(same_units("g", "g,g,g"));
  EXPECT_TRUE(same_units("g, rad/s", "g,rad/s"));
  EXPECT_FALSE(same_units("g", "g,mg"));
  EXPECT_TRUE(same_units("m/s^2", "m / s2"));  // two spellings of one unit
  EXPECT_TRUE(same_units("deg/s", "dps,\xC2\xB0/s"));
  EXPECT_FALSE(same_units("LSB", "counts"));  // raw scales need not agree
  EXPECT_TRUE(same_units("V", " V "));
  EXPECT_EQ(channel_unit("m/s^2,rad/s", 1), "rad/s");
  EXPECT_EQ(channel_unit("g", 5), "g");
  EXPECT_EQ(without_first_channel("s,m/s^2,m/s^2"), "m/s^2,m/s^2");
  EXPECT_EQ(without_first_channel("m/s^2"), "m/s^2");
  EXPECT_FALSE(same_units("", "g"));
  EXPECT_TRUE(same_units("", ""));
  EXPECT_EQ(unit_not_accepted("m/s^2,LSB", kAccelerationUnits).value_or("?"), "LSB");
  EXPECT_EQ(unit_not_accepted("", kAccelerationUnits).value_or("?"), "");
  EXPECT_FALSE(unit_not_accepted("", kAccelerationUnits | kNoUnit));
  EXPECT_FALSE(unit_not_accepted("anything", kAnyUnit));
}

TEST(Units, ClassDescriptionsListTheirUnits) {
  EXPECT_EQ(describe_unit_classes(kAccelerationUnits), "an acceleration (m/s^2, g, mg, ug)");
  EXPECT_EQ(describe_unit_classes(kAccelerationUnits | kAngularRateUnits | kNoUnit),
            "an acceleration (m/s^2, g, mg, ug) or an angular rate (rad/s, mrad/s, deg/s, deg/h), "
            "or no unit");
  EXPECT_EQ(describe_unit_classes(kAnyUnit & ~unit_bit(UnitClass::kRaw)),
            "values in a physical unit, not raw counts (LSB, counts)");
}

}  // namespace
}  // namespace driftflow
