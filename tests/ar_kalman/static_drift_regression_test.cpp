// graphs/static_drift.pbtxt gives the results the previous version gave
// (tests/fixtures/static_drift_regression, README there): every number of
// every result file within 1e-12, every string and every key the same
// (but the per-run "run" block publishing adds, and identify.json's unit
// keys, added later).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;

const fs::path kFixture = fs::path(DRIFTFLOW_FIXTURE_DIR) / "static_drift_regression";

bool close(double now, double before) {
  return std::abs(now - before) <= 1e-12 * std::max(1.0, std::abs(before));
}

// Walks both documents together; every difference is one failure naming its path.
void expect_same(const nlohmann::json& now, const nlohmann::json& before, const std::string& at) {
  if (before.is_number() && now.is_number()) {
    EXPECT_TRUE(close(now.get<double>(), before.get<double>()))
        << at << ": " << now.get<double>() << " now, " << before.get<double>() << " before";
    return;
  }
  ASSERT_EQ(now.type_name(), before.type_name()) << at;
  if (before.is_object()) {
    for (const auto& [key, value] : before.items()) {
      ASSERT_TRUE(now.contains(key)) << at << "." << key << " is gone";
      expect_same(now[key], value, at + "." + key);
    }
    for (const auto& [key, value] : now.items()) {
      EXPECT_TRUE(before.contains(key)) << at << "." << key << " is new";
    }
  } else if (before.is_array()) {
    ASSERT_EQ(now.size(), before.size()) << at;
    for (std::size_t i = 0; i < before.size(); ++i) {
      expect_same(now[i], before[i], at + "[" + std::to_string(i) + "]");
    }
  } else {
    EXPECT_EQ(now, before) << at;
  }
}

TEST(StaticDriftRegression, ResultsEqualThePreviousVersionsWithin1e12) {
  const driftflow::testing::ScratchDir dir("static_drift_regression");
  const auto r = driftflow::testing::run_cli({"run", "graphs/static_drift.pbtxt", "--out",
                                              dir.string(), "--plugin-path", DRIFTFLOW_PLUGIN_DIR},
                                             {.cwd = DRIFTFLOW_SOURCE_DIR});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const char* file : {"allan.json", "kalman.json", "identify.json", "centering.json"}) {
    SCOPED_TRACE(file);
    auto now = driftflow::testing::read_json(dir / file);
    // The "run" block (run id, status) differs from run to run by design:
    // publishing adds it to every JSON result (docs/reliability.md).
    EXPECT_EQ(now["run"]["status"], "complete");
    now.erase("run");
    // Keys added since the fixture was written, not changed values: the
    // identifier now states the unit of its numbers.
    if (std::string(file) == "identify.json") {
      EXPECT_EQ(now["unit"], "m/s^2");
      EXPECT_EQ(now["units"]["best.sigma2"], "(m/s^2)^2");
      now.erase("unit");
      now.erase("units");
    }
    expect_same(now, driftflow::testing::read_json(kFixture / file), file);
  }
  const auto now = driftflow::testing::read_csv(dir / "filtered.csv");
  const auto before = driftflow::testing::read_csv(kFixture / "filtered.csv");
  ASSERT_EQ(now.rows.size(), before.rows.size());
  std::size_t differing = 0;
  std::size_t bit_equal = 0;
  for (std::size_t i = 0; i < before.rows.size(); ++i) {
    ASSERT_EQ(now.rows[i].at(0), before.rows[i].at(0)) << "index of row " << i;
    const double v_now = now.rows[i].at(2);
    const double v_before = before.rows[i].at(1);
    differing += close(v_now, v_before) ? 0 : 1;
    bit_equal += v_now == v_before ? 1 : 0;
    if (differing == 1 && !close(v_now, v_before)) {
      ADD_FAILURE() << "row " << i << ": " << v_now << " now, " << v_before << " before";
    }
  }
  EXPECT_EQ(differing, 0u);
  // The transient (before the covariance reaches its fixed point) is the
  // same recursion, so at least the first rows agree to the bit.
  EXPECT_EQ(now.rows[0].at(2), before.rows[0].at(1));
  RecordProperty("bit_equal_rows", std::to_string(bit_equal));
}

}  // namespace
