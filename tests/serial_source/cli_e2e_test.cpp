// The plugin inside a graph, through the driftflow CLI: a recorded binary
// stream replayed from a file, a garbage stream, and a missing device.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "frame_encoder.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

namespace {

using driftflow::testing::read_json;
using driftflow::testing::ScratchDir;

driftflow::testing::ProcessResult run_graph(const std::vector<std::string>& sets,
                                            const fs::path& out) {
  std::vector<std::string> args{
      "run",           DRIFTFLOW_SOURCE_DIR "/graphs/serial_capture.pbtxt",
      "--plugin-path", DRIFTFLOW_PLUGIN_DIR,
      "--out",         out.string()};
  for (const auto& set : sets) args.insert(args.end(), {"--set", set});
  return driftflow::testing::run_cli(args);
}

std::size_t lines_in(const fs::path& p) {
  std::ifstream in(p);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

// The sets of a binary stream: three i16 fields, a 2-byte counter, CRC-16.
std::vector<std::string> binary_sets(const fs::path& device) {
  return {"source.framing=binary", "source.fields=i16,i16,i16", "source.counter_bytes=2",
          "source.checksum=crc16", "source.scale=0.001",        "source.device=" + device.string()};
}

}  // namespace

TEST(SerialSourceGraph, ReplaysABinaryRecordingWithAGap) {
  if (!fs::exists(DRIFTFLOW_CLI)) GTEST_SKIP() << "driftflow CLI not built: " << DRIFTFLOW_CLI;
  const ScratchDir dir("replay");
  serial::BinaryFramingConfig b;
  b.counter_bytes = 2;
  b.checksum = serial::ChecksumKind::kCrc16CcittFalse;
  serial_emulator::FaultPlan plan;
  plan.drop = {500, 501};
  plan.bad_checksum = {700};
  serial_emulator::FrameEncoder enc(b, {0.001}, plan);
  {
    std::ofstream f(dir / "rec.bin", std::ios::binary);
    for (int k = 0; k < 1000; ++k) {
      const double v[] = {k * 0.001, 1.0, -9.806};
      const auto bytes = enc.encode(static_cast<std::uint64_t>(k), v);
      f.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    }
  }
  const auto r = run_graph(binary_sets(dir / "rec.bin"), dir / "out");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  ASSERT_TRUE(fs::exists(dir / "out" / "serial_stats.json")) << r.out;
  const auto stats = read_json(dir / "out" / "serial_stats.json");
  EXPECT_EQ(stats["good_frames"], 997);
  EXPECT_EQ(stats["bad_checksums"], 1);
  EXPECT_EQ(stats["gaps"], 2);
  EXPECT_EQ(stats["missing_samples"], 3);
  EXPECT_EQ(stats["gap_list"][0]["index"], 500);
  EXPECT_EQ(stats["end_reason"], "end of input");
  EXPECT_EQ(lines_in(dir / "out" / "capture.csv"), 997u + 1);  // + header
  EXPECT_NE(r.out.find("gap: 2 samples missing at index 500"), std::string::npos) << r.out;
}

TEST(SerialSourceGraph, GarbageStreamFailsWithTheWrongBaudMessage) {
  if (!fs::exists(DRIFTFLOW_CLI)) GTEST_SKIP() << "driftflow CLI not built: " << DRIFTFLOW_CLI;
  const ScratchDir dir("garbage");
  {
    std::ofstream f(dir / "noise.bin", std::ios::binary);
    std::uint32_t s = 7;
    for (int i = 0; i < 20000; ++i) {
      s = s * 1664525u + 1013904223u;
      f.put(static_cast<char>(s >> 24));
    }
  }
  const auto r = run_graph(binary_sets(dir / "noise.bin"), dir / "out");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("wrong baud rate"), std::string::npos) << r.out;
  // The evidence survives the failure, among the failed run's files.
  EXPECT_TRUE(fs::exists(dir / "out" / "failed-run" / "serial_stats.json"));
}

TEST(SerialSourceGraph, MissingDeviceFailsWithErrnoText) {
  if (!fs::exists(DRIFTFLOW_CLI)) GTEST_SKIP() << "driftflow CLI not built: " << DRIFTFLOW_CLI;
  const ScratchDir dir("missing");
  const auto r = run_graph({"source.device=/dev/ttyUSB_driftflow_missing"}, dir / "out");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("No such file or directory"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("source"), std::string::npos) << r.out;
}

TEST(SerialSourceGraph, UnsupportedBaudIsABadParameter) {
  if (!fs::exists(DRIFTFLOW_CLI)) GTEST_SKIP() << "driftflow CLI not built: " << DRIFTFLOW_CLI;
  const ScratchDir dir("baud");
  const auto r = run_graph({"source.device=/dev/null", "source.baud=460500"}, dir / "out");
  EXPECT_NE(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("460800"), std::string::npos) << r.out;
}
