// The live static-drift graph (graphs/serial_static.pbtxt) on a sensor whose
// data turn out white: the serial emulator streams white noise on a pty, the
// identifier sends ARMA(0,0), and the Kalman filter takes it as the AR(0)
// model it is (a white state, constant gain) instead of failing at the end
// and losing the capture's Allan result.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using driftflow::testing::read_json;
using driftflow::testing::ScratchDir;

constexpr std::size_t kFrames = 3000;

// Three axes at rest, white: x, y around 0, z around -g (the serial_static
// graph reads column 3), 0.3 mg of noise as the emulator's accelerometer.
void write_white_record(const fs::path& path) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.3e-3 * 9.80665);
  std::ofstream out(path);
  char line[96];
  for (std::size_t k = 0; k < kFrames; ++k) {
    std::snprintf(line, sizeof line, "%.6f,%.6f,%.6f\n", noise(rng), noise(rng),
                  -9.80665 + noise(rng));
    out << line;
  }
}

TEST(WhiteLiveGraph, ArmaZeroZeroFromTheIdentifierIsFilteredAndTheAllanResultWritten) {
  const fs::path emulator = fs::path(DRIFTFLOW_BINARY_DIR) / "bin/driftflow-serial-emulator";
  if (!fs::exists(emulator)) GTEST_SKIP() << emulator << " not built";
  const ScratchDir dir("white_live");
  write_white_record(dir / "white.csv");
  // 10x the sensor's 100 Hz: 3 s of streaming; then the port stays open and
  // silent, and the graph ends on that silence (read_timeout_ms).
  auto emu = driftflow::testing::spawn(
      {emulator.string(), "--source", "csv", "--csv", (dir / "white.csv").string(), "--csv-columns",
       "1,2,3", "--rate", "100", "--speedup", "10", "--count", std::to_string(kFrames),
       "--linger-ms", "60000", "--link", (dir / "tty").string()},
      dir / "emulator.log");
  ASSERT_GT(emu.pid, 0);
  ASSERT_NE(driftflow::testing::wait_for(dir / "emulator.log", "device:", &emu), "")
      << driftflow::testing::read_text(dir / "emulator.log");
  // max_p = 0: the identifier's order on white data is AIC's choice, and AIC
  // picks a spurious AR(1..3) on some white records; with AR(0) the only AR
  // order the identifier sends exactly what it sends for a white record
  // (ARMA(0,0)) on every run of this test.
  const auto r = driftflow::testing::run_cli(
      {"run", DRIFTFLOW_SOURCE_DIR "/graphs/serial_static.pbtxt", "--plugin-path",
       DRIFTFLOW_PLUGIN_DIR, "--out", (dir / "out").string(), "--set",
       "source.device=" + (dir / "tty").string(), "--set", "source.read_timeout_ms=1500", "--set",
       "identify.max_p=0"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(r.out.find("nothing to filter with"), std::string::npos) << r.out;

  const auto id = read_json(dir / "out/identify.json");
  ASSERT_EQ(id["best"]["p"], 0);
  ASSERT_EQ(id["best"]["q"], 0);
  const std::size_t n = id["n"].get<std::size_t>();
  EXPECT_GT(n, kFrames / 2) << "most frames should arrive";

  // The filter: AR(0), r = 0 since white data cannot tell q from r, q the
  // identifier's innovation variance, gain 1 (z passed through), all said.
  const auto k = read_json(dir / "out/kalman.json");
  EXPECT_EQ(k["models_received"], 1);
  EXPECT_EQ(k["model_received"]["form"], "AR(0), white state");
  EXPECT_TRUE(k["phi"].empty());
  EXPECT_EQ(k["r"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(k["q"].get<double>(), id["best"]["sigma2"].get<double>());
  EXPECT_EQ(k["source"]["q"], "model (innovation variance)");
  ASSERT_EQ(k["gain_k"].size(), 1u);
  EXPECT_EQ(k["gain_k"][0].get<double>(), 1.0);
  EXPECT_EQ(k["samples"].get<std::size_t>(), n);
  EXPECT_NE(k["per_channel"][0]["filter"].get<std::string>().find("passed through"),
            std::string::npos);
  ASSERT_TRUE(k.contains("notes"));
  EXPECT_NE(k["notes"][0].get<std::string>().find("not identifiable"), std::string::npos);

  // The capture's Allan result exists, and the pass-through filter leaves
  // the curve as it was.
  const auto allan = read_json(dir / "out/allan.json");
  ASSERT_EQ(allan["streams"].size(), 2u);
  const auto& raw = allan["streams"][0]["adev"];
  const auto& filtered = allan["streams"][1]["adev"];
  ASSERT_EQ(raw.size(), filtered.size());
  ASSERT_GT(raw.size(), 3u);
  for (std::size_t i = 0; i < raw.size(); ++i) {
    EXPECT_NEAR(filtered[i].get<double>(), raw[i].get<double>(), 1e-12 * raw[i].get<double>());
  }
}

}  // namespace
