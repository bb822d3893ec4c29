// Parameter text conversion and checks (shared by graph files and --set).
#include "driftflow/params.hpp"

#include <gtest/gtest.h>

namespace driftflow {
namespace {

TEST(Params, ParsesEachType) {
  EXPECT_EQ(parse_int(" 42 "), 42);
  EXPECT_DOUBLE_EQ(parse_double("-9.80665"), -9.80665);
  EXPECT_DOUBLE_EQ(parse_double("1e-3"), 1e-3);
  EXPECT_TRUE(parse_bool("true"));
  EXPECT_FALSE(parse_bool("off"));
  EXPECT_EQ(parse_double_list("0.5, -0.25,1"), (std::vector<double>{0.5, -0.25, 1}));
  EXPECT_EQ(parse_double_list("[0.5]"), (std::vector<double>{0.5}));
  EXPECT_TRUE(parse_double_list("").empty());
}

TEST(Params, RejectsMalformedText) {
  EXPECT_THROW(parse_int("4.5"), ParamError);
  EXPECT_THROW(parse_int("12abc"), ParamError);
  EXPECT_THROW(parse_double("abc"), ParamError);
  EXPECT_THROW(parse_double("nan"), ParamError);
  EXPECT_THROW(parse_bool("maybe"), ParamError);
  EXPECT_THROW(parse_double_list("1, x"), ParamError);
}

TEST(Params, ChecksRangesAndChoices) {
  auto gain = param("gain", ParamType::kDouble, "1", "").range(0, 10);
  EXPECT_EQ(check_param_value(gain, "5"), "");
  EXPECT_EQ(check_param_value(gain, "11"), "expected a value in [0, 10], got 11");
  auto mode = param("mode", ParamType::kString, "a", "").one_of({"a", "b"});
  EXPECT_EQ(check_param_value(mode, "c"), "expected one of a|b, got 'c'");
  auto taps = param("taps", ParamType::kDoubleList, "", "").range(-1, 1);
  EXPECT_EQ(check_param_value(taps, "0.5, 2"), "expected a value in [-1, 1], got 2");
  // Bounds and values in full, so that the message says why: whole numbers
  // as written, others as the shortest text that reads back the same.
  auto batch = param("batch", ParamType::kInt, "1", "").range(1, 1048576);
  EXPECT_EQ(check_param_value(batch, "1048577"), "expected a value in [1, 1048576], got 1048577");
  auto rate = param("rate", ParamType::kDouble, "1", "").range(1e-9, 1e100);
  EXPECT_EQ(check_param_value(rate, "0.0000000001"),
            "expected a value in [1e-09, 1e+100], got 1e-10");
  EXPECT_EQ(check_param_value(gain, "10.000001"), "expected a value in [0, 10], got 10.000001");
}

TEST(Params, DefaultsGivenValuesAndRequired) {
  Params p("node", {param("a", ParamType::kInt, "3", ""), param("b", ParamType::kDouble, "", "")},
           {{"b", "2.5"}});
  EXPECT_EQ(p.get<std::int64_t>("a"), 3);
  EXPECT_FALSE(p.given("a"));
  EXPECT_TRUE(p.has("a"));
  EXPECT_DOUBLE_EQ(p.get<double>("b"), 2.5);
  Params missing("node", {param("b", ParamType::kDouble, "", "")}, {});
  EXPECT_FALSE(missing.has("b"));
  EXPECT_THROW(missing.get<double>("b"), std::runtime_error);
  EXPECT_THROW(p.get<double>("a"), std::logic_error) << "type mismatch is a plugin bug";
}

}  // namespace
}  // namespace driftflow
