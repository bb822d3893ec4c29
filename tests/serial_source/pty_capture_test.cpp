// End to end below the framework: emulator -> pty -> device -> parser ->
// assembler, with faults injected at known frames and the exact counts
// asserted. Expected numbers are worked out by hand from the fault plan.
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "binary_framer.hpp"
#include "capture_rig.hpp"
#include "test_support.hpp"
#include "text_framer.hpp"
#include "uart_misclock.hpp"

namespace fs = std::filesystem;
using serial_emulator::FaultPlan;
using serial_emulator::FrameEncoder;
using serial_emulator::TextEncoding;
using serial_test::ramp;
using serial_test::Rig;

namespace {

serial::BinaryFramingConfig binary_layout(serial::ChecksumKind checksum, std::size_t counter = 2) {
  serial::BinaryFramingConfig b;
  b.sync = {0xAA, 0x55};
  b.fields = {serial::FieldType::kInt16, serial::FieldType::kInt16, serial::FieldType::kInt16};
  b.counter_bytes = counter;
  b.checksum = checksum;
  b.scale = {0.001};
  return b;
}

std::unique_ptr<serial::FrameParser> binary_parser(const serial::BinaryFramingConfig& b) {
  return std::make_unique<serial::BinaryFramer>(b);
}

std::unique_ptr<serial::FrameParser> text_parser(bool counter) {
  serial::TextFramingConfig t;
  if (counter) {
    t.columns = {1, 2, 3};
    t.counter_column = 0;
  } else {
    t.columns = {0, 1, 2};
  }
  return std::make_unique<serial::TextFramer>(t);
}

serial::CaptureConfig capture_config(unsigned baud) {
  serial::CaptureConfig c;
  c.device.baud = baud;
  c.max_bad_fraction = 1.0;  // off unless a test is about it
  return c;
}

// Every delivered sample carries the ramp value of its stream index: no
// sample invented, none shifted.
void expect_ramp(const serial_test::Batches& out, std::size_t expected_count) {
  const auto samples = out.samples();
  ASSERT_EQ(samples.size(), expected_count);
  for (const auto& [index, v] : samples) {
    const auto want = ramp(index);
    ASSERT_EQ(v.size(), 3u);
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(v[c], want[c], 1e-9) << "index " << index;
  }
}

}  // namespace

TEST(PtyCapture, TextAtSeveralBaudRates) {
  for (unsigned baud : {9600u, 115200u, 460800u, 921600u}) {
    TextEncoding t;
    Rig rig(FrameEncoder(t), capture_config(baud), text_parser(false));
    rig.send(0, 300);
    rig.capture->stop("test");
    const auto s = rig.capture->stats();
    EXPECT_EQ(s.parse.good_frames, 300u) << baud;
    EXPECT_EQ(s.parse.malformed_lines, 0u);
    EXPECT_EQ(s.device_kind, "tty");
    expect_ramp(rig.out, 300);
  }
}

TEST(PtyCapture, TextLfAndCrLineEndsAndSemicolons) {
  for (const char* le : {"\n", "\r"}) {
    TextEncoding t;
    t.line_end = le;
    t.delimiter = ';';
    serial::TextFramingConfig cfg;
    cfg.delimiter = ';';
    cfg.columns = {0, 1, 2};
    Rig rig(FrameEncoder(t), capture_config(57600), std::make_unique<serial::TextFramer>(cfg));
    rig.send(0, 100);
    rig.capture->stop("test");
    expect_ramp(rig.out, 100);
  }
}

TEST(PtyCapture, BinaryAtSeveralBaudRatesAndChecksums) {
  const std::pair<unsigned, serial::ChecksumKind> cases[] = {
      {230400, serial::ChecksumKind::kCrc16CcittFalse},
      {500000, serial::ChecksumKind::kCrc32},
      {576000, serial::ChecksumKind::kSum8},
      {921600, serial::ChecksumKind::kXor8},
      {115200, serial::ChecksumKind::kNone}};
  for (const auto& [baud, checksum] : cases) {
    const auto b = binary_layout(checksum);
    Rig rig(FrameEncoder(b, {0.001}), capture_config(baud), binary_parser(b));
    rig.send(0, 500);
    rig.capture->stop("test");
    const auto s = rig.capture->stats();
    EXPECT_EQ(s.parse.good_frames, 500u) << serial::to_string(checksum);
    EXPECT_EQ(s.parse.resyncs, 0u);
    EXPECT_EQ(s.gaps.gaps, 0u);
    expect_ramp(rig.out, 500);
  }
}

TEST(PtyCapture, BinaryFaultsGiveExactCounts) {
  FaultPlan plan;
  plan.drop = {10, 11, 12, 50};
  plan.bad_checksum = {20, 80};
  plan.garbage_before = {{30, 17}, {120, 5}};
  plan.truncate = {150};
  const auto b = binary_layout(serial::ChecksumKind::kCrc16CcittFalse);
  Rig rig(FrameEncoder(b, {0.001}, plan), capture_config(115200), binary_parser(b));
  rig.send(0, 200);
  rig.capture->stop("test");
  const auto s = rig.capture->stats();
  // 200 frames - 4 dropped - 2 damaged - 1 truncated; garbage costs no frame.
  EXPECT_EQ(s.parse.good_frames, 193u);
  EXPECT_EQ(s.parse.bad_checksums, 2u);
  EXPECT_EQ(s.parse.resyncs, 3u);  // two garbage runs + the truncated frame
  EXPECT_EQ(s.gaps.gaps, 5u);
  EXPECT_EQ(s.gaps.missing_samples, 7u);
  ASSERT_EQ(rig.out.gaps.size(), 5u);
  const std::pair<std::uint64_t, std::uint64_t> want[] = {
      {10, 3}, {20, 1}, {50, 1}, {80, 1}, {150, 1}};
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(rig.out.gaps[i].index, want[i].first);
    EXPECT_EQ(rig.out.gaps[i].missing, want[i].second);
    EXPECT_FALSE(rig.out.gaps[i].estimated);
  }
  expect_ramp(rig.out, 193);
}

TEST(PtyCapture, CounterWrapsWithoutFalseGaps) {
  const auto b = binary_layout(serial::ChecksumKind::kCrc16CcittFalse, 1);  // wraps every 256
  FaultPlan plan;
  plan.drop = {255, 256};  // lost across the wrap
  Rig rig(FrameEncoder(b, {0.001}, plan), capture_config(115200), binary_parser(b));
  rig.send(0, 600);
  rig.capture->stop("test");
  ASSERT_EQ(rig.out.gaps.size(), 1u);
  EXPECT_EQ(rig.out.gaps[0].index, 255u);
  EXPECT_EQ(rig.out.gaps[0].missing, 2u);
  expect_ramp(rig.out, 598);
}

TEST(PtyCapture, TextFaultsGiveExactCounts) {
  FaultPlan plan;
  plan.drop = {10};
  plan.bad_checksum = {20};  // a digit replaced by 'x'
  plan.garbage_before = {{30, 12}};
  plan.truncate = {40};
  TextEncoding t;
  t.counter_column = true;
  Rig rig(FrameEncoder(t, plan), capture_config(115200), text_parser(true));
  rig.send(0, 200);
  rig.capture->stop("test");
  const auto s = rig.capture->stats();
  EXPECT_EQ(s.parse.good_frames, 197u);
  EXPECT_EQ(s.parse.malformed_lines, 3u);  // damaged, garbage line, truncated
  EXPECT_EQ(s.gaps.gaps, 3u);              // 10 dropped, 20 and 40 unusable
  EXPECT_EQ(s.gaps.missing_samples, 3u);
  expect_ramp(rig.out, 197);
}

TEST(PtyCapture, FarEndClosingMidStreamIsAClearErrorAfterTheIntactFrames) {
  const auto b = binary_layout(serial::ChecksumKind::kCrc16CcittFalse);
  Rig rig(FrameEncoder(b, {0.001}), capture_config(115200), binary_parser(b));
  rig.send(0, 50);
  auto half = rig.encoder.encode(50, ramp(50));
  half.resize(half.size() / 2);
  rig.write(half);
  rig.drain();
  rig.pty.hangup();
  std::string message;
  try {
    for (int i = 0; i < 100; ++i) rig.capture->step(20);
  } catch (const serial::SerialError& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("vanished"), std::string::npos) << message;
  EXPECT_NE(message.find("reconnect"), std::string::npos) << message;
  const auto s = rig.capture->stats();
  EXPECT_EQ(s.parse.good_frames, 50u);
  EXPECT_EQ(s.parse.truncated_bytes, half.size());
  EXPECT_EQ(s.disconnects, 1u);
  expect_ramp(rig.out, 50);
  EXPECT_FALSE(rig.capture->step(0));  // ended
}

TEST(PtyCapture, ReconnectReportsTheExactGapFromTheCounter) {
  const driftflow::testing::ScratchDir dir("rc");
  const auto b = binary_layout(serial::ChecksumKind::kCrc16CcittFalse);
  auto cfg = capture_config(115200);
  cfg.reconnect = true;
  cfg.reconnect_initial_ms = 5;
  cfg.reconnect_max_ms = 20;
  {
    Rig rig(FrameEncoder(b, {0.001}), cfg, binary_parser(b), (dir / "ttyEMU").string());
    rig.send(0, 50);
    rig.pty.hangup();  // unplugged ...
    rig.pty.reopen();  // ... and plugged in again: a new /dev/pts/N behind the same link
    const auto limit = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (rig.capture->stats().reconnects == 0) {
      ASSERT_LT(std::chrono::steady_clock::now(), limit) << "no reconnect";
      ASSERT_TRUE(rig.capture->step(20));
    }
    rig.written = rig.capture->stats().parse.bytes_fed;  // the new pty starts empty
    rig.send(57, 100);                                   // frames 50..56 were made while unplugged
    rig.capture->stop("test");
    const auto s = rig.capture->stats();
    EXPECT_EQ(s.disconnects, 1u);
    EXPECT_EQ(s.reconnects, 1u);
    EXPECT_EQ(s.parse.good_frames, 93u);
    ASSERT_EQ(rig.out.gaps.size(), 1u);
    EXPECT_EQ(rig.out.gaps[0].index, 50u);
    EXPECT_EQ(rig.out.gaps[0].missing, 7u);
    EXPECT_EQ(rig.out.gaps[0].cause, "reconnect");
    EXPECT_FALSE(rig.out.gaps[0].estimated);
    expect_ramp(rig.out, 93);
    EXPECT_GE(rig.out.notices.size(), 2u);  // "vanished; reconnecting", "is back"
  }
}

TEST(PtyCapture, ReadTimeoutEndsASilentStream) {
  TextEncoding t;
  auto cfg = capture_config(115200);
  cfg.read_timeout_ms = 30;
  Rig rig(FrameEncoder(t), cfg, text_parser(false));
  rig.send(0, 10);
  bool more = true;
  for (int i = 0; i < 500 && more; ++i) more = rig.capture->step(20);
  EXPECT_FALSE(more);
  const auto s = rig.capture->stats();
  EXPECT_NE(s.end_reason.find("read timeout"), std::string::npos) << s.end_reason;
  expect_ramp(rig.out, 10);
}

namespace {
// A sensor at `actual` baud read by a port set to `configured`.
std::string wrong_baud_error(bool binary, double actual, double configured) {
  auto cfg = capture_config(static_cast<unsigned>(configured));
  cfg.max_bad_fraction = 0.5;
  cfg.bad_window_bytes = 256;
  const auto b = binary_layout(serial::ChecksumKind::kCrc16CcittFalse);
  TextEncoding t;
  Rig rig(binary ? FrameEncoder(b, {0.001}) : FrameEncoder(t), cfg,
          binary ? binary_parser(b) : text_parser(false));
  try {
    for (std::uint64_t k = 0; k < 400; ++k) {
      rig.write(
          serial_emulator::misclocked_receive(rig.encoder.encode(k, ramp(k)), actual, configured));
      rig.drain();
    }
  } catch (const serial::SerialError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(PtyCapture, WrongBaudRateIsReportedAsSuch) {
  for (bool binary : {false, true}) {
    for (const auto& [actual, configured] : {std::pair{115200.0, 9600.0}, {9600.0, 115200.0}}) {
      const auto msg = wrong_baud_error(binary, actual, configured);
      EXPECT_NE(msg.find("wrong baud rate"), std::string::npos)
          << (binary ? "binary " : "text ") << actual << "->" << configured << ": " << msg;
      EXPECT_NE(msg.find("max_bad_fraction"), std::string::npos) << msg;
    }
  }
}

TEST(PtyCapture, CorrectBaudPassesTheGarbageCheck) {
  EXPECT_EQ(wrong_baud_error(true, 115200, 115200), "");
  EXPECT_EQ(wrong_baud_error(false, 115200, 115200), "");
}

TEST(FileReplay, BinaryFileIsReadToTheEnd) {
  const driftflow::testing::ScratchDir dir("file");
  const auto b = binary_layout(serial::ChecksumKind::kCrc32);
  FaultPlan plan;
  plan.drop = {100};
  FrameEncoder enc(b, {0.001}, plan);
  {
    std::ofstream f(dir / "rec.bin", std::ios::binary);
    for (std::uint64_t k = 0; k < 1000; ++k) {
      const auto bytes = enc.encode(k, ramp(k));
      f.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    }
  }
  serial::CaptureConfig cfg;
  cfg.device.path = (dir / "rec.bin").string();
  serial_test::Batches out;
  serial::AssemblerConfig a;
  serial::SerialCapture cap(cfg, binary_parser(b), a, out);
  int steps = 0;
  while (cap.step(10)) ASSERT_LT(++steps, 10000);
  const auto s = cap.stats();
  EXPECT_EQ(s.device_kind, "file");
  EXPECT_EQ(s.end_reason, "end of input");
  EXPECT_EQ(s.parse.good_frames, 999u);
  ASSERT_EQ(out.gaps.size(), 1u);
  EXPECT_EQ(out.gaps[0].index, 100u);
  expect_ramp(out, 999);
}

TEST(FileReplay, ZeroByteDeviceEndsCleanly) {
  serial::CaptureConfig cfg;
  cfg.device.path = "/dev/null";
  serial_test::Batches out;
  serial::SerialCapture cap(cfg, text_parser(false), {}, out);
  EXPECT_FALSE(cap.step(10));
  EXPECT_EQ(cap.stats().parse.bytes_fed, 0u);
  EXPECT_EQ(cap.stats().end_reason, "end of input");
  EXPECT_TRUE(out.batches.empty());
}

TEST(FileReplay, UnopenablePathFailsAtStartWithErrnoText) {
  serial::CaptureConfig cfg;
  cfg.device.path = "/dev/ttyUSB_driftflow_missing";
  serial_test::Batches out;
  try {
    serial::SerialCapture cap(cfg, text_parser(false), {}, out);
    FAIL() << "opened a missing device";
  } catch (const serial::SerialError& e) {
    EXPECT_NE(std::string(e.what()).find("No such file or directory"), std::string::npos);
  }
}
