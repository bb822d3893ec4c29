// A live serial capture killed and resumed: the sensor does not wait, so
// what it sent while no one read the port cannot come back. The resumed
// capture goes on with the stream index of its checkpoint and reports
// those samples as a gap measured by the frame counter; every row is
// still the sample its index says, and no index is written twice.
#include <chrono>
#include <thread>

#include "checkpoint_cli.hpp"
#include "kill_resume.hpp"

namespace driftflow::checkpoint_test {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

constexpr int kFrames = 10'000;
constexpr int kRate = 2'000;

TEST(SerialKillResume, AResumedCaptureReportsTheOutageAsAGapAndWritesEachIndexOnce) {
  const fs::path emulator = fs::path(DRIFTFLOW_BINARY_DIR) / "bin/driftflow-serial-emulator";
  if (!fs::exists(emulator) || !plugins_built({"serial_source", "csv_sink"})) {
    GTEST_SKIP() << "the serial emulator or serial_source is not built";
  }
  testing::ScratchDir scratch("serial_kill");
  const fs::path dir = scratch.path();
  // A ramp (frame k carries k * 0.001) with the frame number first, in
  // real time; then the port stays open and silent, and the capture ends
  // on that silence.
  auto emu =
      testing::spawn({emulator.string(), "--source", "ramp", "--framing", "text", "--counter",
                      "--rate", std::to_string(kRate), "--count", std::to_string(kFrames),
                      "--linger-ms", "60000", "--link", (dir / "tty").string()},
                     dir / "emulator.log");
  ASSERT_NE(testing::wait_for(dir / "emulator.log", "device:", &emu), "")
      << testing::read_text(dir / "emulator.log");
  std::vector<std::string> args{"run",
                                std::string(DRIFTFLOW_SOURCE_DIR) + "/graphs/serial_capture.pbtxt",
                                "--out",
                                (dir / "out").string(),
                                "--checkpoint",
                                (dir / "state").string(),
                                "--checkpoint-every",
                                "100ms"};
  for (const std::string& set : std::vector<std::string>{
           "source.device=" + (dir / "tty").string(), "source.columns=2", "source.counter_column=1",
           "source.sample_rate_hz=" + std::to_string(kRate), "source.read_timeout_ms=1500",
           "source.unit=m/s^2"}) {
    args.insert(args.end(), {"--set", set});
  }
  testing::Child first = testing::spawn_cli(args, dir / "first.log");
  std::mt19937 rng(std::random_device{}());
  std::uint64_t last = 0;
  ASSERT_TRUE(kill_after_own_checkpoint(first, dir / "state", 500ms, rng, last));
  std::this_thread::sleep_for(300ms);  // the sensor goes on meanwhile
  args.push_back("--resume");
  const auto resumed = testing::run_cli(args);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out;
  EXPECT_NE(resumed.out.find("resumed the capture at stream index"), std::string::npos)
      << resumed.out;

  const auto rows = testing::read_sink_samples(dir / "out" / "capture.csv");
  ASSERT_GT(rows.size(), 100u);
  // The first frame read anchors index 0 at its frame number: every row is
  // then the frame its index says, before the kill and after the resume.
  const double offset = rows.front().value - 0.001 * static_cast<double>(rows.front().index);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (i > 0) {
      ASSERT_GT(rows[i].index, rows[i - 1].index) << "row " << i;
    }
    ASSERT_NEAR(rows[i].value - 0.001 * static_cast<double>(rows[i].index), offset, 1e-7)
        << "row " << i << " index " << rows[i].index;
  }
  // What is not in the file is in the report, as a gap of the resume.
  const auto stats = testing::read_json(dir / "out" / "serial_stats.json");
  const std::uint64_t missing = stats["missing_samples"].get<std::uint64_t>();
  EXPECT_EQ(rows.size() + missing, rows.back().index + 1);
  bool resume_gap = false;
  for (const auto& gap : stats["gap_list"]) resume_gap = resume_gap || gap["cause"] == "resume";
  EXPECT_TRUE(resume_gap) << stats.dump(1);
  EXPECT_GT(missing, 0u) << "the outage lost no sample: " << stats.dump(1);
}

}  // namespace
}  // namespace driftflow::checkpoint_test
