#pragma once
// One capture session: device + framing parser + sample assembler, with the
// policies that make a live stream trustworthy:
//   - the device vanishes: reopen with exponential backoff (reconnect) and
//     report the outage as a gap, or fail with a clear error;
//   - silence longer than read_timeout ends the stream;
//   - a window of bytes that is mostly garbage (wrong baud rate, wrong
//     framing) fails with an error that says so (max_bad_fraction);
//   - batches leave when full or after max_latency.
// step() never blocks longer than its wait argument, so a caller can poll a
// stop flag between steps.
#include <memory>
#include <string>

#include "frame_parser.hpp"
#include "sample_assembler.hpp"
#include "serial_device.hpp"

namespace serial {

struct CaptureConfig {
  DeviceConfig device;
  bool reconnect = false;
  int reconnect_initial_ms = 100;
  int reconnect_max_ms = 5000;
  int read_timeout_ms = 0;        // 0: wait for data forever
  double max_bad_fraction = 0.5;  // >= 1 disables the check
  std::size_t bad_window_bytes = 1024;
  std::size_t read_chunk = 4096;
};

struct CaptureStats {
  ParseStats parse;
  GapStats gaps;
  std::uint64_t reads = 0;
  std::uint64_t reconnects = 0;   // successful reopens
  std::uint64_t disconnects = 0;  // times the device vanished
  std::string device_kind;
  std::string end_reason;  // why the stream ended ("" while running)
};

std::int64_t monotonic_ns();

class SerialCapture {
 public:
  // Opens the device (throws SerialError if it cannot be opened).
  SerialCapture(CaptureConfig config, std::unique_ptr<FrameParser> parser,
                AssemblerConfig assembler, BatchHandler& handler);

  // Waits at most wait_ms for input and processes it. Returns false when the
  // stream has ended (end_reason says why); throws SerialError on a fatal
  // condition after flushing every intact sample received so far.
  bool step(int wait_ms);
  // Ends the stream now (stop requested): parses what is buffered, flushes.
  void stop(const std::string& reason);

  CaptureStats stats() const;
  // Checkpoints (capture_state.cpp): the assembler's state and the
  // counts the capture report gives, so a resumed capture goes on with the
  // same stream index and reports the outage as a gap.
  void save(driftflow::StateWriter& out) const;
  void restore(driftflow::StateReader& in);
  const FrameParser& parser() const { return *parser_; }

 private:
  void open_device();
  void on_vanished(const std::string& why, std::int64_t now);
  void try_reopen(std::int64_t now, int wait_ms);
  void check_bad_fraction();
  void end(const std::string& reason);

  CaptureConfig config_;
  std::unique_ptr<FrameParser> parser_;
  BatchHandler& handler_;
  SampleAssembler assembler_;
  std::unique_ptr<SerialDevice> device_;
  std::vector<std::uint8_t> chunk_;
  std::int64_t last_data_ns_ = 0;
  std::int64_t next_attempt_ns_ = 0;
  int backoff_ms_ = 0;
  std::uint64_t window_fed_ = 0, window_bad_ = 0;
  std::uint64_t reads_ = 0, reconnects_ = 0, disconnects_ = 0;
  std::string device_kind_;
  std::string end_reason_;
  bool ended_ = false;
};

}  // namespace serial
