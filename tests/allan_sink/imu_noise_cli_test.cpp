// The noise terms of a 6-axis record through `driftflow allan`: one table
// for accelerometer and gyroscope columns in their own units, Kalibr's
// imu.yaml read back by a YAML parser (PyYAML, what Kalibr itself uses) and
// equal to the table, and the refusals a careless user meets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <tuple>
#include <vector>

#include "test_noise.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;

constexpr double kFs = 100.0;
constexpr std::size_t kSamples = std::size_t{1} << 17;
// Accelerometer columns in m/s^2, gyroscope columns in deg/s: the table and
// the Kalibr file must give the gyroscope in rad/s.
constexpr double kAccelN = 8e-4;  // m/s^2/sqrt(Hz)
constexpr double kAccelK = 1e-4;  // m/s^3/sqrt(Hz); crosses N near 14 s
constexpr double kGyroN = 0.02;   // deg/s/sqrt(Hz)
constexpr double kGyroK = 2e-3;   // deg/s^2/sqrt(Hz); crosses N near 17 s
constexpr double kRadPerDeg = std::numbers::pi / 180.0;

class ImuNoiseCli : public ::testing::Test {
 protected:
  // One record for every test of the suite: writing and parsing it is most
  // of their time.
  static void SetUpTestSuite() {
    record_dir_ = new driftflow::testing::ScratchDir("imu_noise_record");
    std::vector<std::vector<double>> columns;
    for (int c = 0; c < 6; ++c) {
      const bool gyro = c >= 3;
      const double n = gyro ? kGyroN : kAccelN, k = gyro ? kGyroK : kAccelK;
      auto white = allan_test::white(kSamples, n * std::sqrt(kFs), 10 + c, gyro ? 0.0 : -9.8);
      const auto walk = allan_test::random_walk(kSamples, k / std::sqrt(kFs), 20 + c);
      for (std::size_t i = 0; i < kSamples; ++i) white[i] += walk[i];
      columns.push_back(std::move(white));
    }
    std::ofstream out(csv());
    out.precision(17);
    for (std::size_t i = 0; i < kSamples; ++i) {
      for (int c = 0; c < 6; ++c) out << (c ? "," : "") << columns[c][i];
      out << '\n';
    }
  }
  static void TearDownTestSuite() {
    delete record_dir_;
    record_dir_ = nullptr;
  }
  static fs::path csv() { return *record_dir_ / "imu6.csv"; }

  driftflow::testing::ProcessResult allan(std::vector<std::string> extra) {
    std::vector<std::string> args = {"allan",     csv().string(), "--rate",  "100",
                                     "--columns", "1,2,3,4,5,6",  "--names", "ax,ay,az,gx,gy,gz"};
    args.insert(args.end(), extra.begin(), extra.end());
    return driftflow::testing::run_cli(args, {.merge_stderr = false});
  }

  static inline driftflow::testing::ScratchDir* record_dir_ = nullptr;
  const driftflow::testing::ScratchDir dir_{"imu_noise_cli"};
};

const std::string kUnits = "--unit=m/s^2,m/s^2,m/s^2,deg/s,deg/s,deg/s";

// The value one axis gives Kalibr: the fitted term in SI where resolved,
// else its upper bound in SI (from the table's own numbers).
double axis_si(const nlohmann::json& stream, const char* term) {
  const auto& t = stream["noise_fit"]["terms"][term];
  return t[t["resolved"].get<bool>() ? "in" : "upper_bound_in"][0]["value"].get<double>();
}

TEST_F(ImuNoiseCli, SixAxisTableGivesEachTermInSiAndDatasheetUnits) {
  const auto r = allan({kUnits});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["streams"].size(), 6u);
  const char* names[] = {"ax", "ay", "az", "gx", "gy", "gz"};
  for (int c = 0; c < 6; ++c) {
    const auto& s = j["streams"][c];
    EXPECT_EQ(s["label"], names[c]);
    const bool gyro = c >= 3;
    const auto& fit = s["noise_fit"];
    EXPECT_EQ(fit["quantity"], gyro ? "angular rate" : "acceleration");
    const auto& n = fit["terms"]["white_noise"];
    const auto& k = fit["terms"]["rate_random_walk"];
    EXPECT_EQ(n["name"], gyro ? "angle random walk" : "velocity random walk");
    ASSERT_TRUE(n["resolved"].get<bool>());
    ASSERT_TRUE(k["resolved"].get<bool>());
    // Within 3 standard errors of the simulated values, in the column's unit.
    EXPECT_NEAR(n["value"].get<double>(), gyro ? kGyroN : kAccelN,
                3 * n["std_error"].get<double>());
    EXPECT_NEAR(k["value"].get<double>(), gyro ? kGyroK : kAccelK,
                3 * k["std_error"].get<double>());
    // SI first, then the datasheet units (closed-form conversions).
    const double nv = n["value"];
    if (gyro) {
      EXPECT_EQ(n["in"][0]["unit"], "rad/s/sqrt(Hz)");
      EXPECT_NEAR(n["in"][0]["value"].get<double>(), nv * kRadPerDeg, 1e-12 * nv);
      EXPECT_EQ(n["in"][1]["unit"], "deg/sqrt(h)");
      EXPECT_NEAR(n["in"][1]["value"].get<double>(), nv * 60.0, 1e-12 * nv);
      EXPECT_EQ(k["in"][0]["unit"], "rad/s^2/sqrt(Hz)");
    } else {
      EXPECT_EQ(n["in"][0]["unit"], "m/s^2/sqrt(Hz)");
      EXPECT_EQ(n["in"][1]["unit"], "m/s/sqrt(h)");
      EXPECT_NEAR(n["in"][1]["value"].get<double>(), nv * 60.0, 1e-12 * nv);
      EXPECT_EQ(k["in"][0]["unit"], "m/s^3/sqrt(Hz)");
    }
    // The read-outs say what they are.
    EXPECT_NE(s["velocity_random_walk"]["convention"].get<std::string>().find("tau = 1 s"),
              std::string::npos);
    EXPECT_NE(s["bias_instability"]["convention"].get<std::string>().find("0.664"),
              std::string::npos);
  }
  // stderr has the one-line summary per channel.
  EXPECT_NE(r.err.find("gx (angular rate) fit:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("deg/sqrt(h)"), std::string::npos) << r.err;
}

TEST_F(ImuNoiseCli, KalibrFileParsesAsYamlAndEqualsTheTable) {
  const auto yaml = dir_ / "imu.yaml";
  const auto r = allan({kUnits, "--kalibr", yaml.string(), "--kalibr-inflation", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(fs::exists(yaml));
  EXPECT_FALSE(fs::exists(yaml.string() + ".tmp"));
  // A YAML 1.1 reader, as Kalibr's: every value must come back as a number.
  const auto py = driftflow::testing::run_process(
      {DRIFTFLOW_PYTHON3, "-c",
       "import json, sys, yaml; print(json.dumps(yaml.safe_load(open(sys.argv[1]))))",
       yaml.string()});
  ASSERT_EQ(py.exit_code, 0) << py.out;
  const auto k = nlohmann::json::parse(py.out);
  EXPECT_EQ(k["rostopic"], "/imu0");
  ASSERT_TRUE(k["update_rate"].is_number()) << py.out;
  EXPECT_EQ(k["update_rate"].get<double>(), 100.0);
  auto largest = [&](int first, const char* term) {
    double v = 0.0;
    for (int c = first; c < first + 3; ++c) v = std::max(v, axis_si(j["streams"][c], term));
    return 2.0 * v;  // the inflation factor
  };
  for (const auto& [key, first, term] :
       {std::tuple{"accelerometer_noise_density", 0, "white_noise"},
        std::tuple{"accelerometer_random_walk", 0, "rate_random_walk"},
        std::tuple{"gyroscope_noise_density", 3, "white_noise"},
        std::tuple{"gyroscope_random_walk", 3, "rate_random_walk"}}) {
    ASSERT_TRUE(k[key].is_number()) << key << ": " << py.out;
    const double expected = largest(first, term);
    EXPECT_NEAR(k[key].get<double>(), expected, 1e-6 * expected) << key;
  }
  // And the gyroscope really is in rad/s: near the simulated deg/s values converted.
  EXPECT_NEAR(k["gyroscope_noise_density"].get<double>() / 2.0, kGyroN * kRadPerDeg,
              0.1 * kGyroN * kRadPerDeg);
}

TEST_F(ImuNoiseCli, RefusesUnitlessKalibrAndChannelListsOfTheWrongLength) {
  auto r = allan({"--kalibr", (dir_ / "k.yaml").string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("kalibr_file"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("angular-rate unit"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "k.yaml"));

  r = allan({"--unit=m/s^2,m/s^2,rad/s"});
  EXPECT_EQ(r.exit_code, 2);  // a usage error, said of the option
  EXPECT_NE(r.err.find("--unit m/s^2,m/s^2,rad/s: 3 units for 6 channel(s)"), std::string::npos)
      << r.err;

  r = allan({kUnits, "--fit-terms", "N,X"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("fit_terms: 'X' is not a term"), std::string::npos) << r.err;
}

TEST(ImuNoiseRealRecord, TStickSixAxesFitAgreesWithTheOneSecondReadOut) {
  const fs::path data = fs::path(DRIFTFLOW_SHARED_DATA_DIR) / "repoimu_tstick_static_100hz.csv";
  if (!fs::exists(data)) GTEST_SKIP() << "real recordings not present at " << data;
  const auto r = driftflow::testing::run_cli(
      {"allan", data.string(), "--rate", "100", "--columns", "6,7,8,9,10,11", "--skip-lines", "2",
       "--delimiter", "semicolon", "--unit=m/s^2,m/s^2,m/s^2,rad/s,rad/s,rad/s"},
      {.merge_stderr = false});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["streams"].size(), 6u);
  for (const auto& s : j["streams"]) {
    // Three minutes of a sensor at rest: white noise dominates up to tens of
    // seconds, so the fitted N and the -1/2 line read at 1 s are two
    // estimates of one number.
    const auto& n = s["noise_fit"]["terms"]["white_noise"];
    ASSERT_TRUE(n["resolved"].get<bool>()) << s["label"];
    ASSERT_TRUE(s["velocity_random_walk"]["value"].is_number()) << s["label"];
    const double readout = s["velocity_random_walk"]["value"];
    EXPECT_NEAR(n["value"].get<double>() / readout, 1.0, 0.1) << s["label"];
  }
}

TEST(ImuNoiseGraph, SimulatedSixAxisGraphCarriesUnitsPerChannelToTheTableAndImuYaml) {
  // graphs/imu_noise.pbtxt sets no channel_units: the simulator's batches
  // list one unit per channel, and the sink must read them so.
  const driftflow::testing::ScratchDir dir{"imu_noise_graph"};
  const auto r = driftflow::testing::run_cli(
      {"run", (fs::path(DRIFTFLOW_SOURCE_DIR) / "graphs/imu_noise.pbtxt").string(), "--out",
       dir.string(), "--set", "sim.duration_s=600"},
      {.merge_stderr = false});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "allan.json"));
  ASSERT_EQ(j["streams"].size(), 6u);
  for (int c = 0; c < 6; ++c) {
    const auto& s = j["streams"][c];
    const bool gyro = c >= 3;
    EXPECT_EQ(s["unit"], gyro ? "rad/s" : "m/s^2") << c;
    EXPECT_EQ(s["noise_fit"]["quantity"], gyro ? "angular rate" : "acceleration") << c;
  }
  EXPECT_EQ(j["streams"][3]["label"], "gx");
  // The white noise of ten minutes at 200 Hz is well determined: the
  // graph's own N values (its header comment) within 3 standard errors.
  for (int c = 0; c < 6; ++c) {
    const auto& n = j["streams"][c]["noise_fit"]["terms"]["white_noise"];
    EXPECT_NEAR(n["in"][0]["value"].get<double>(), c < 3 ? 1.5e-3 : 8.7e-5,
                3 * n["std_error_in"][0]["value"].get<double>())
        << c;
  }
  EXPECT_TRUE(fs::exists(dir / "imu.yaml"));
  EXPECT_TRUE(fs::exists(dir / "allan_noise.csv"));
}

}  // namespace
