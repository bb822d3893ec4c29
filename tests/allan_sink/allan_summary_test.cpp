// Noise coefficients read off the curve, the unit conversions and the
// result files (JSON shape, CSV, SVG).
#include "allan_summary.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <string>
#include <vector>

#include "allan_report.hpp"
#include "svg_plot.hpp"
#include "test_noise.hpp"

namespace {

// A curve made from the IEEE 952 model terms added in quadrature:
// sigma^2 = N^2 / tau + (0.664 B)^2 + K^2 tau / 3 on an octave grid.
allan::Curve model_curve(double n_vrw, double b, double k_rrw) {
  allan::Curve c;
  c.sample_rate_hz = 100.0;
  c.n = 1u << 24;
  for (std::size_t m = 1; m <= (1u << 23); m *= 2) {
    allan::CurvePoint p;
    p.m = m;
    p.tau = static_cast<double>(m) / c.sample_rate_hz;
    p.terms = c.n + 1 - 2 * m;
    const double f = 0.664 * b;
    p.adev = std::sqrt(n_vrw * n_vrw / p.tau + f * f + k_rrw * k_rrw * p.tau / 3.0);
    p.adev_lo = p.adev * 0.9;
    p.adev_hi = p.adev * 1.1;
    c.points.push_back(p);
  }
  return c;
}

TEST(AllanSummary, ReadsNBAndKOffAQuadratureModelCurve) {
  const double n = 1e-3, b = 2e-5, k = 1e-6;
  const auto s = allan::summarize(model_curve(n, b, k));
  ASSERT_TRUE(s.velocity_random_walk.found);
  ASSERT_TRUE(s.rate_random_walk.found);
  EXPECT_FALSE(s.velocity_random_walk.approximate);
  EXPECT_NEAR(s.velocity_random_walk.value / n, 1.0, 0.02);
  EXPECT_NEAR(s.rate_random_walk.value / k, 1.0, 0.03);
  EXPECT_DOUBLE_EQ(s.velocity_random_walk.read_tau, 1.0);
  EXPECT_DOUBLE_EQ(s.rate_random_walk.read_tau, 3.0);
  // The analytic minimum of the model is where the VRW and RRW terms are
  // equal, tau* = sqrt(3) N / K, sigma* = sqrt((0.664 B)^2 + 2 N K / sqrt 3);
  // the octave grid finds it within a factor 2 in tau, 5 % in sigma.
  const double tau_star = std::sqrt(3.0) * n / k;
  const double sigma_star = std::sqrt(std::pow(0.664 * b, 2) + 2 * n * k / std::sqrt(3.0));
  EXPECT_GE(s.bias.adev, sigma_star);
  EXPECT_LT(s.bias.adev, sigma_star * 1.05);
  EXPECT_FALSE(s.bias.at_curve_end);
  EXPECT_GT(s.bias.tau, tau_star / 2.0);
  EXPECT_LT(s.bias.tau, tau_star * 2.0);
}

TEST(AllanSummary, WhiteNoiseGivesVrwSigmaOverSqrtFsAndNoRrw) {
  const double sigma = 0.02, fs = 100.0;
  allan::CurveOptions o;
  const auto c = allan::compute_curve(allan_test::white(1 << 16, sigma, 11), fs, o);
  const auto s = allan::summarize(c);
  ASSERT_TRUE(s.velocity_random_walk.found);
  // N = sigma / sqrt(fs) (m/s^2/sqrt(Hz)); the fit is dominated by the
  // small-tau points whose 1-sigma relative error is ~0.3 %.
  EXPECT_NEAR(s.velocity_random_walk.value / (sigma / std::sqrt(fs)), 1.0, 0.02);
  EXPECT_GE(s.velocity_random_walk.points, 8u);
  // Falling all the way: the minimum is the last point and says so.
  EXPECT_TRUE(s.bias.at_curve_end || s.bias.index + 3 >= c.points.size());
}

TEST(AllanSummary, CurveWithoutSlopeRegionsReportsNotFound) {
  allan::Curve c;
  c.sample_rate_hz = 1.0;
  for (std::size_t m = 1; m <= 64; m *= 2) {
    allan::CurvePoint p;
    p.m = m;
    p.tau = static_cast<double>(m);
    p.terms = 1000;
    p.adev = std::pow(p.tau, -1.0);  // slope -1: white phase, neither -1/2 nor +1/2
    c.points.push_back(p);
  }
  const auto s = allan::summarize(c);
  EXPECT_FALSE(s.velocity_random_walk.found);
  EXPECT_FALSE(s.rate_random_walk.found);
  EXPECT_TRUE(s.bias.at_curve_end);
}

TEST(AllanReport, MilliGConversions) {
  const double g = allan::kStandardGravity;
  EXPECT_DOUBLE_EQ(*allan::to_mg(9.80665, "m/s^2", g), 1000.0);
  EXPECT_DOUBLE_EQ(*allan::to_mg(9.80665e-3, "m / s^2", g), 1.0);
  EXPECT_DOUBLE_EQ(*allan::to_mg(0.5, "g", g), 500.0);
  EXPECT_DOUBLE_EQ(*allan::to_mg(0.5, "mg", g), 0.5);
  EXPECT_DOUBLE_EQ(*allan::to_mg(500.0, "ug", g), 0.5);
  EXPECT_FALSE(allan::to_mg(1.0, "rad/s", g).has_value());
  EXPECT_FALSE(allan::to_mg(1.0, "", g).has_value());
}

std::vector<allan::StreamResult> two_streams() {
  std::vector<allan::StreamResult> r(2);
  const double fs = 100.0;
  r[0].label = "raw";
  r[0].unit = "m/s^2";
  r[0].curve = allan::compute_curve(allan_test::white(12000, 3e-3, 5), fs, {});
  r[1].label = "filtered";
  r[1].unit = "m/s^2";
  r[1].curve = allan::compute_curve(allan_test::white(12000, 3e-4, 6), fs, {});
  for (auto& s : r) s.summary = allan::summarize(s.curve);
  return r;
}

TEST(AllanReport, JsonHasTheIssueShapeWithUnitsAndIeee952Values) {
  const auto results = two_streams();
  const auto j = allan::report_json(results, allan::kStandardGravity, "t");
  ASSERT_EQ(j["streams"].size(), 2u);
  const auto& s = j["streams"][0];
  EXPECT_EQ(s["label"], "raw");
  EXPECT_EQ(s["unit"], "m/s^2");
  EXPECT_EQ(s["sample_rate_hz"], 100.0);
  EXPECT_EQ(s["n"], 12000);
  for (const char* key : {"tau", "adev", "adev_lo", "adev_hi", "terms", "m", "edf"}) {
    EXPECT_EQ(s[key].size(), 13u) << key;  // m = 1 .. 4096
  }
  const auto& b = s["bias_instability"];
  const double adev = b["adev"].get<double>();
  EXPECT_DOUBLE_EQ(b["mg"].get<double>(), adev / 9.80665 * 1000.0);
  EXPECT_DOUBLE_EQ(b["ieee952_adev"].get<double>(), adev / 0.664);
  EXPECT_DOUBLE_EQ(b["ieee952_mg"].get<double>(), adev / 0.664 / 9.80665 * 1000.0);
  EXPECT_TRUE(b.contains("tau"));
  const auto& vrw = s["velocity_random_walk"];
  EXPECT_EQ(vrw["unit"], "m/s^2/sqrt(Hz)");
  EXPECT_NEAR(vrw["value"].get<double>() / 3e-4, 1.0, 0.05);  // 3e-3 / sqrt(100)
  EXPECT_DOUBLE_EQ(vrw["m_per_s_per_sqrt_h"].get<double>(), vrw["value"].get<double>() * 60.0);
  EXPECT_EQ(s["rate_random_walk"]["unit"], "m/s^2*sqrt(Hz)");
  EXPECT_NE(s["ci"]["method"].get<std::string>().find("chi-squared"), std::string::npos);
  EXPECT_EQ(j["streams"][1]["label"], "filtered");
}

TEST(AllanReport, CsvHasOneRowPerStreamAndTau) {
  const auto csv = allan::report_csv(two_streams());
  EXPECT_EQ(csv.rfind("label,unit,tau_s,m,terms,adev,adev_lo,adev_hi,edf\n", 0), 0u);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 2 * 13);
  EXPECT_NE(csv.find("\nraw,m/s^2,0.01,1,11999,"), std::string::npos);
  EXPECT_NE(csv.find("\nfiltered,m/s^2,40.96,4096,3809,"), std::string::npos);
}

TEST(AllanReport, SvgHasOneCurvePerStreamErrorBarsMinimaAndLabelledAxes) {
  const auto results = two_streams();
  const std::string svg =
      svgplot::render_svg(allan::report_plot(results, allan::kStandardGravity, "Static record"));
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  const auto count = [&](const std::string& what) {
    std::size_t n = 0;
    for (auto p = svg.find(what); p != std::string::npos; p = svg.find(what, p + 1)) ++n;
    return n;
  };
  // One solid curve per stream plus its dashed -1/2 fit line (white noise
  // has no +1/2 region).
  EXPECT_EQ(count("<path "), 4u);
  EXPECT_EQ(count("stroke-dasharray=\"7 5\""), 2u);
  EXPECT_EQ(count("r=\"7.5\""), 2u);             // one ringed minimum per stream
  EXPECT_GE(count("stroke-width=\"1.1\""), 2u);  // an error-bar group per stream
  EXPECT_NE(svg.find("averaging time"), std::string::npos);
  EXPECT_NE(svg.find("(m/s\u00B2)"), std::string::npos);
  EXPECT_NE(svg.find(">raw: min "), std::string::npos);  // legend carries the minimum
  EXPECT_NE(svg.find(">filtered: min "), std::string::npos);
  EXPECT_NE(svg.find(" mg at "), std::string::npos);
  EXPECT_NE(svg.find("Static record"), std::string::npos);
  EXPECT_NE(svg.find("font-size=\"10\">-2</tspan>"), std::string::npos);  // decade 10^-2
}

}  // namespace
