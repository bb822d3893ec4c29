// The estimator against published reference values (NIST SP 1065 / Riley
// Table III, NBS Monograph 140) and against an independent numpy/scipy
// implementation (tests/fixtures/allan_sink/make_reference.py).
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "allan_curve.hpp"
#include "test_support.hpp"

namespace {

const std::string kFixtures = std::string(DRIFTFLOW_FIXTURE_DIR) + "/allan_sink/";

// NIST SP 1065 sec. 12.3: n0 = 1234567890, n_{i+1} = 16807 n_i mod (2^31 - 1).
std::vector<double> nbs1000() {
  std::vector<double> y;
  std::uint64_t n = 1234567890;
  for (int i = 0; i < 1000; ++i) {
    y.push_back(static_cast<double>(n) / 2147483647.0);
    n = (16807 * n) % 2147483647;
  }
  return y;
}

nlohmann::json load_json(const std::string& name) {
  return driftflow::testing::read_json(kFixtures + name);
}

allan::Curve curve_at(const std::vector<double>& y, double fs, std::vector<double> m) {
  allan::CurveOptions o;
  o.grid = {allan::GridKind::kExplicitMultiples, std::move(m)};
  return allan::compute_curve(y, fs, o);
}

TEST(AllanReference, Nbs1000PointSetMatchesPublishedOverlappingAdev) {
  const auto c = curve_at(nbs1000(), 1.0, {1, 10, 100});
  ASSERT_EQ(c.points.size(), 3u);
  // Riley, NIST SP 1065 p. 108 / "The Calculation of Time Domain Frequency
  // Stability" Table III: 7 significant digits.
  EXPECT_NEAR(c.points[0].adev / 2.922319e-01, 1.0, 5e-7);
  EXPECT_NEAR(c.points[1].adev / 9.159953e-02, 1.0, 5e-7);
  EXPECT_NEAR(c.points[2].adev / 3.241343e-02, 1.0, 5e-7);
  EXPECT_EQ(c.points[0].terms, 999u);  // N_phase - 2m = 1001 - 2
  EXPECT_EQ(c.points[2].terms, 801u);
}

TEST(AllanReference, NbsMonograph140TenPointSetMatchesPublished) {
  const std::vector<double> y = {892, 809, 823, 798, 671, 644, 883, 903, 677};
  const auto c = curve_at(y, 1.0, {1, 2});
  EXPECT_NEAR(c.points[0].adev / 91.22945, 1.0, 5e-7);
  EXPECT_NEAR(c.points[1].adev / 85.95287, 1.0, 5e-7);
}

TEST(AllanReference, EveryTauOfTheNbsSetMatchesNumpyAndScipyChi2Interval) {
  const auto ref = load_json("nbs1000_reference.json");
  allan::CurveOptions o;
  o.grid.kind = allan::GridKind::kAll;  // m = 1..500
  const auto c = allan::compute_curve(nbs1000(), 1.0, o);
  const auto& pts = ref["points"];
  ASSERT_EQ(c.points.size(), pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto& p = c.points[i];
    SCOPED_TRACE("m = " + std::to_string(p.m));
    EXPECT_EQ(p.m, pts[i]["m"].get<std::size_t>());
    EXPECT_EQ(p.terms, pts[i]["terms"].get<std::size_t>());
    EXPECT_NEAR(p.adev / pts[i]["adev"].get<double>(), 1.0, 1e-11);
    EXPECT_NEAR(p.edf / pts[i]["edf"].get<double>(), 1.0, 1e-12);
    // boost::math chi-squared quantiles against scipy.stats.chi2.ppf
    EXPECT_NEAR(p.adev_lo / pts[i]["adev_lo"].get<double>(), 1.0, 1e-10);
    EXPECT_NEAR(p.adev_hi / pts[i]["adev_hi"].get<double>(), 1.0, 1e-10);
  }
  EXPECT_NE(c.ci_method.find("chi-squared 68.27 %"), std::string::npos) << c.ci_method;
}

std::vector<double> read_column(const std::string& name) {
  std::ifstream in(kFixtures + name);
  EXPECT_TRUE(in) << "missing fixture " << kFixtures + name;
  std::vector<double> y;
  for (double v; in >> v;) y.push_back(v);
  return y;
}

void expect_matches(const allan::Curve& c, const nlohmann::json& rows) {
  ASSERT_EQ(c.points.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    SCOPED_TRACE("m = " + std::to_string(c.points[i].m));
    EXPECT_EQ(c.points[i].m, rows[i]["m"].get<std::size_t>());
    EXPECT_DOUBLE_EQ(c.points[i].tau, rows[i]["tau"].get<double>());
    EXPECT_EQ(c.points[i].terms, rows[i]["terms"].get<std::size_t>());
    EXPECT_NEAR(c.points[i].adev / rows[i]["adev"].get<double>(), 1.0, 1e-10);
    EXPECT_NEAR(c.points[i].adev_lo / rows[i]["adev_lo"].get<double>(), 1.0, 1e-10);
    EXPECT_NEAR(c.points[i].adev_hi / rows[i]["adev_hi"].get<double>(), 1.0, 1e-10);
  }
}

TEST(AllanReference, GravityOffsetRecordMatchesNumpyOnOctaveAndDecadeGrids) {
  // -9.80665 m/s^2 offset, sigma 2e-3: the integrated series must not lose
  // the small differences to the offset.
  const auto y = read_column("offset_rw.csv");
  const auto ref = load_json("offset_rw_reference.json");
  ASSERT_EQ(y.size(), ref["n"].get<std::size_t>());
  const double fs = ref["sample_rate_hz"].get<double>();
  allan::CurveOptions o;
  o.grid.kind = allan::GridKind::kOctave;
  expect_matches(allan::compute_curve(y, fs, o), ref["octave"]);
  o.grid.kind = allan::GridKind::kDecade;
  expect_matches(allan::compute_curve(y, fs, o), ref["decade"]);
}

}  // namespace
