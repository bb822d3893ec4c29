// The device layer on its own: open errors, files, FIFOs, /dev/null,
// termios settings on a pty, exclusive access.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "pty_pair.hpp"
#include "serial_device.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using serial::DeviceConfig;
using serial::SerialDevice;
using serial::SerialError;

namespace {
std::string error_of(const DeviceConfig& c) {
  try {
    SerialDevice d(c);
  } catch (const SerialError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(SerialDevice, UnopenablePathGivesPathAndErrnoText) {
  DeviceConfig c;
  c.path = "/nonexistent/ttyUSB9";
  const auto msg = error_of(c);
  EXPECT_NE(msg.find("/nonexistent/ttyUSB9"), std::string::npos) << msg;
  EXPECT_NE(msg.find("No such file or directory"), std::string::npos) << msg;
}

TEST(SerialDevice, UnsupportedBaudListsTheSupportedOnes) {
  DeviceConfig c;
  c.path = "/dev/null";
  c.baud = 460500;
  const auto msg = error_of(c);
  EXPECT_NE(msg.find("460500"), std::string::npos) << msg;
  EXPECT_NE(msg.find("460800"), std::string::npos) << msg;
}

TEST(SerialDevice, HighBaudConstantsExist) {
  for (unsigned b : {230400u, 460800u, 500000u, 576000u, 921600u, 1000000u}) {
    EXPECT_TRUE(serial::baud_constant(b)) << b;
  }
  EXPECT_EQ(*serial::baud_constant(921600), static_cast<unsigned>(B921600));
  EXPECT_FALSE(serial::baud_constant(12345));
}

TEST(SerialDevice, DirectoryIsRejected) {
  DeviceConfig c;
  c.path = "/tmp";
  EXPECT_NE(error_of(c).find("directory"), std::string::npos);
}

TEST(SerialDevice, ZeroByteFileEndsAtOnce) {
  const driftflow::testing::ScratchDir dir("empty");
  std::ofstream(dir / "empty.txt").close();
  DeviceConfig c;
  c.path = (dir / "empty.txt").string();
  SerialDevice d(c);
  EXPECT_EQ(d.kind(), serial::DeviceKind::kFile);
  std::uint8_t buf[64];
  EXPECT_EQ(d.read(buf, 100).status, serial::ReadStatus::kEnd);
}

TEST(SerialDevice, DevNullEndsAtOnce) {
  DeviceConfig c;
  c.path = "/dev/null";
  SerialDevice d(c);
  std::uint8_t buf[64];
  EXPECT_EQ(d.read(buf, 100).status, serial::ReadStatus::kEnd);
}

TEST(SerialDevice, FifoWaitsForAWriterThenEnds) {
  const driftflow::testing::ScratchDir dir("fifo");
  const auto path = (dir / "f").string();
  ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
  DeviceConfig c;
  c.path = path;
  SerialDevice d(c);
  EXPECT_EQ(d.kind(), serial::DeviceKind::kFifo);
  std::uint8_t buf[64];
  // No writer yet: a timeout, not an end of stream.
  EXPECT_EQ(d.read(buf, 10).status, serial::ReadStatus::kTimeout);
  std::thread writer([&] { std::ofstream(path) << "1,2,3\n"; });
  writer.join();
  std::string got;
  for (int i = 0; i < 100; ++i) {
    const auto r = d.read(buf, 100);
    if (r.status == serial::ReadStatus::kData) got.append(buf, buf + r.bytes);
    if (r.status == serial::ReadStatus::kEnd) break;
    ASSERT_NE(r.status, serial::ReadStatus::kVanished);
  }
  EXPECT_EQ(got, "1,2,3\n");
}

TEST(SerialDevice, PtyIsConfiguredRawAtTheRequestedSettings) {
  serial_emulator::PtyPair pty;
  DeviceConfig c;
  c.path = pty.device_path();
  c.baud = 921600;
  c.stop_bits = 2;
  SerialDevice d(c);
  EXPECT_EQ(d.kind(), serial::DeviceKind::kTty);
  termios tio{};
  ASSERT_EQ(::tcgetattr(d.fd(), &tio), 0);
  EXPECT_EQ(cfgetispeed(&tio), static_cast<speed_t>(B921600));
  EXPECT_EQ(tio.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
  EXPECT_TRUE(tio.c_cflag & CSTOPB);
  EXPECT_FALSE(tio.c_cflag & (PARENB | CRTSCTS));
  EXPECT_FALSE(tio.c_lflag & (ICANON | ECHO));
  EXPECT_FALSE(tio.c_iflag & (IXON | ICRNL));
  std::uint8_t buf[8];
  EXPECT_EQ(d.read(buf, 5).status, serial::ReadStatus::kTimeout);
}

// A Linux pty forces 8 data bits and no parity (it has no UART): the
// settings are read back after tcsetattr, so a refused setting is an error
// instead of a silently different line.
TEST(SerialDevice, SettingsTheDriverRefusesAreAnError) {
  serial_emulator::PtyPair pty;
  DeviceConfig c;
  c.path = pty.device_path();
  c.data_bits = 7;
  c.parity = serial::Parity::kEven;
  const auto msg = error_of(c);
  EXPECT_NE(msg.find("did not accept"), std::string::npos) << msg;
  EXPECT_NE(msg.find("7 data bits"), std::string::npos) << msg;
}

TEST(SerialDevice, ExclusiveOpenRefusesASecondReader) {
  if (::geteuid() == 0) GTEST_SKIP() << "root bypasses TIOCEXCL; run as a normal user to check";
  serial_emulator::PtyPair pty;
  DeviceConfig c;
  c.path = pty.device_path();
  SerialDevice first(c);
  const auto msg = error_of(c);
  EXPECT_NE(msg.find("exclusive"), std::string::npos) << msg;
}

TEST(SerialDevice, HangupIsReportedAsVanished) {
  serial_emulator::PtyPair pty;
  DeviceConfig c;
  c.path = pty.device_path();
  SerialDevice d(c);
  const std::vector<std::uint8_t> hello = {'h', 'i'};
  ASSERT_TRUE(pty.write_all(hello));
  pty.hangup();
  std::uint8_t buf[64];
  std::string got;
  serial::ReadResult r;
  for (int i = 0; i < 50; ++i) {
    r = d.read(buf, 100);
    if (r.status == serial::ReadStatus::kData) got.append(buf, buf + r.bytes);
    if (r.status == serial::ReadStatus::kVanished) break;
  }
  EXPECT_EQ(r.status, serial::ReadStatus::kVanished);
  EXPECT_FALSE(r.error.empty());
}
