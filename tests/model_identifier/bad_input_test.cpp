// Bad input gives a clear exception naming the problem, never a crash or a
// silently wrong table.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "adf.hpp"
#include "correlogram.hpp"
#include "identify.hpp"

namespace model_identifier {
namespace {

std::vector<double> noise(std::size_t n) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> d;
  std::vector<double> x(n);
  for (double& v : x) v = d(rng);
  return x;
}

void expect_message(const std::function<void()>& f, const std::string& part) {
  try {
    f();
    FAIL() << "no exception; expected one mentioning '" << part << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST(BadInput, TooFewSamplesForTheLargestModel) {
  const auto x = noise(40);
  expect_message([&] { identify(x, IdentifyOptions{}); }, "need at least 80");
}

TEST(BadInput, ConstantSeries) {
  const std::vector<double> x(500, -9.81);  // identify checks constancy before ADF
  expect_message([&] { identify(x, IdentifyOptions{}); }, "constant");
  expect_message([&] { adf_test(x, AdfOptions{}); }, "constant");
  expect_message([&] { acf(x, 5); }, "constant");
}

// The unit-root tests run beside the ARMA grid: when they fail, that is the
// error identify() reports (not the grid stopped by it), as if they had run
// first. A straight line's differences are constant: the regression is
// degenerate.
TEST(BadInput, ADegenerateUnitRootRegressionIsTheErrorIdentifyReports) {
  std::vector<double> ramp(1000);
  for (std::size_t i = 0; i < ramp.size(); ++i) ramp[i] = static_cast<double>(i);
  expect_message([&] { identify(ramp, IdentifyOptions{}); }, "adf_test: lag-search regression");
}

TEST(BadInput, NanAndInfNameTheSample) {
  auto x = noise(500);
  x[123] = std::numeric_limits<double>::quiet_NaN();
  expect_message([&] { identify(x, IdentifyOptions{}); }, "sample 123 is NaN");
  expect_message([&] { adf_test(x, AdfOptions{}); }, "sample 123");
  x[123] = 0.0;
  x[7] = -std::numeric_limits<double>::infinity();
  expect_message([&] { identify(x, IdentifyOptions{}); }, "sample 7 is infinite");
  expect_message([&] { pacf(x, 5, PacfMethod::kOls); }, "sample 7");
}

TEST(BadInput, AdfMaxlagTooLargeAndTooShortSeries) {
  const auto x = noise(20);
  AdfOptions options;
  options.maxlag = 9;  // n/2 - 1 - 1 = 8 for 'c'
  expect_message([&] { adf_test(x, options); }, "maxlag 9");
  const auto tiny = noise(3);
  options.maxlag = -1;
  options.regression = AdfRegression::kConstantTrend;
  expect_message([&] { adf_test(tiny, options); }, "too few");
}

TEST(BadInput, OrdersOutOfRange) {
  const auto x = noise(2000);
  IdentifyOptions options;
  options.max_p = 9;
  expect_message([&] { identify(x, options); }, "max_p");
  expect_message([&] { pacf(x, 1000, PacfMethod::kYuleWalker); }, "n/2");
}

}  // namespace
}  // namespace model_identifier
