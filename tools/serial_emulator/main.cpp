// driftflow-serial-emulator: a sensor on a pseudo-terminal. Creates a pty
// pair, prints the device path for serial_source, and streams text or binary
// frames of a simulated (or replayed) accelerometer at the real rate, with
// optional faults. See docs/serial.md for a two-terminal session.
#include <signal.h>
#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "frame_encoder.hpp"
#include "pty_pair.hpp"
#include "sample_generator.hpp"
#include "source_config.hpp"
#include "uart_misclock.hpp"

namespace {

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

const char* kUsage = R"(usage: driftflow-serial-emulator [options]
Creates a pseudo-terminal, prints "device: /dev/pts/N", and streams samples to it.

source:   --source accel|ramp|csv   (accel: MXC4005XC at rest, 3 axes, seeded)
          --csv FILE --csv-columns 1,2,3 --csv-delimiter ';' --csv-skip N
          --rate HZ (100)  --speedup X (1; 0 = as fast as the reader takes it)
          --count N (0 = until Ctrl-C)  --seed S (1)  --link PATH (stable symlink)
          --linger-ms M (0: after --count frames, keep the port open M ms, silent,
                         as a sensor that stopped streaming but is still plugged in)
text:     --framing text --delimiter comma|semicolon|tab|space --decimals D (6)
          --counter (first field = frame number) --line-end crlf|lf|cr
binary:   --framing binary --sync AA55 --fields i16,i16,i16 --endian little|big
          --counter-bytes 0|1|2|4 --checksum none|sum8|xor8|crc16|crc32
          --scale S (value per LSB for integer fields; default 9.80665/1024)
faults:   --garbage-every N [--garbage-bytes K]  --bad-checksum-every N
          --drop-every N  --truncate-every N
          --disconnect-after N [--disconnect-ms M (1000)]   (hang up, then a new pty)
          --baud B --wrong-baud R   (bytes as a UART at R would receive them at B)
)";

struct Options {
  std::map<std::string, std::string> values;
  bool has(const std::string& k) const { return values.count(k) > 0; }
  std::string get(const std::string& k, const std::string& def) const {
    const auto it = values.find(k);
    return it == values.end() ? def : it->second;
  }
  double num(const std::string& k, double def) const {
    return has(k) ? std::stod(values.at(k)) : def;
  }
};

Options parse(int argc, char** argv) {
  static const char* kFlags[] = {"--counter", "--help"};
  Options o;
  for (int i = 1; i < argc; ++i) {
    std::string key = argv[i];
    if (key.rfind("--", 0) != 0) throw std::runtime_error("unexpected argument " + key);
    bool flag = false;
    for (auto* f : kFlags) flag = flag || key == f;
    if (flag) {
      o.values[key.substr(2)] = "1";
      continue;
    }
    if (i + 1 >= argc) throw std::runtime_error(key + " needs a value");
    o.values[key.substr(2)] = argv[++i];
  }
  return o;
}

char delimiter_of(const std::string& name) {
  if (name == "comma" || name == ",") return ',';
  if (name == "semicolon" || name == ";") return ';';
  if (name == "tab") return '\t';
  if (name == "space") return ' ';
  throw std::runtime_error("unknown delimiter " + name);
}

void sleep_until(const timespec& t) {
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr) == EINTR && !g_stop) {
  }
}

int run(const Options& o) {
  using namespace serial_emulator;
  const double rate = o.num("rate", 100);
  const double speedup = o.num("speedup", 1);
  const auto count = static_cast<std::uint64_t>(o.num("count", 0));
  const auto seed = static_cast<std::uint64_t>(o.num("seed", 1));

  std::unique_ptr<SampleGenerator> gen;
  const auto source = o.get("source", o.has("csv") ? "csv" : "accel");
  if (source == "accel") {
    gen = make_accelerometer(rate, seed);
  } else if (source == "ramp") {
    gen = make_ramp({0.0, 1.0, 2.0}, 0.001);
  } else if (source == "csv") {
    gen = make_csv_replay(o.get("csv", ""),
                          serial::parse_columns(o.get("csv-columns", "1"), "--csv-columns"),
                          delimiter_of(o.get("csv-delimiter", "comma")),
                          static_cast<std::size_t>(o.num("csv-skip", 0)));
  } else {
    throw std::runtime_error("unknown --source " + source);
  }

  FaultPlan faults;
  faults.seed = seed;
  faults.drop_every = static_cast<std::uint64_t>(o.num("drop-every", 0));
  faults.bad_checksum_every = static_cast<std::uint64_t>(o.num("bad-checksum-every", 0));
  faults.truncate_every = static_cast<std::uint64_t>(o.num("truncate-every", 0));
  faults.garbage_every = static_cast<std::uint64_t>(o.num("garbage-every", 0));
  faults.garbage_bytes = static_cast<std::size_t>(o.num("garbage-bytes", 16));

  std::unique_ptr<FrameEncoder> encoder;
  if (o.get("framing", "text") == "binary") {
    serial::BinaryFramingConfig b;
    b.sync = serial::parse_hex_bytes(o.get("sync", "AA55"), "--sync");
    b.fields = serial::parse_fields(o.get("fields", "i16,i16,i16"), "--fields");
    b.big_endian = o.get("endian", "little") == "big";
    b.counter_bytes = static_cast<std::size_t>(o.num("counter-bytes", 2));
    const auto kind = serial::parse_checksum_kind(o.get("checksum", "crc16"));
    if (!kind) throw std::runtime_error("unknown --checksum");
    b.checksum = *kind;
    serial::validate(b);
    encoder = std::make_unique<FrameEncoder>(b, std::vector<double>{o.num("scale", 9.80665 / 1024)},
                                             faults);
  } else {
    TextEncoding t;
    t.delimiter = delimiter_of(o.get("delimiter", "comma"));
    t.decimals = static_cast<int>(o.num("decimals", 6));
    t.counter_column = o.has("counter");
    const auto le = o.get("line-end", "crlf");
    t.line_end = le == "lf" ? "\n" : le == "cr" ? "\r" : "\r\n";
    encoder = std::make_unique<FrameEncoder>(t, faults);
  }

  const double baud = o.num("baud", 115200);
  const double wrong_baud = o.num("wrong-baud", 0);
  const auto disconnect_after = static_cast<std::uint64_t>(o.num("disconnect-after", 0));
  const double disconnect_ms = o.num("disconnect-ms", 1000);

  PtyPair pty(o.get("link", ""));
  std::printf("device: %s\n", pty.device_path().c_str());
  std::fflush(stdout);

  std::vector<double> values(gen->channels());
  timespec t0{};
  clock_gettime(CLOCK_MONOTONIC, &t0);
  const double period_ns = speedup > 0 ? 1e9 / (rate * speedup) : 0;
  std::uint64_t unsent = 0;
  auto send = [&](std::vector<std::uint8_t> bytes) {
    if (wrong_baud > 0) bytes = misclocked_receive(bytes, baud, wrong_baud);
    // Nobody reading and the pty full: the bytes are lost, as on a real line.
    if (!bytes.empty() && !pty.write_all(bytes, 0)) ++unsent;
  };
  send(encoder->preamble());
  for (std::uint64_t k = 0; (count == 0 || k < count) && !g_stop; ++k) {
    gen->next(values);
    if (period_ns > 0) {
      const double due = static_cast<double>(k) * period_ns;
      timespec t = t0;
      const auto ns = static_cast<long long>(due) + t0.tv_nsec;
      t.tv_sec += static_cast<time_t>(ns / 1'000'000'000);
      t.tv_nsec = static_cast<long>(ns % 1'000'000'000);
      sleep_until(t);
    }
    if (disconnect_after > 0 && k == disconnect_after) {
      pty.hangup();
      std::fprintf(stderr, "emulator: hung up after %llu frames\n",
                   static_cast<unsigned long long>(k));
      const auto gap_frames = static_cast<std::uint64_t>(disconnect_ms * 1e-3 * rate);
      timespec pause{static_cast<time_t>(disconnect_ms / 1000),
                     static_cast<long>(std::fmod(disconnect_ms, 1000.0) * 1e6)};
      nanosleep(&pause, nullptr);
      // The sensor kept sampling while unplugged: those frames are lost.
      for (std::uint64_t i = 0; i < gap_frames; ++i) gen->next(values);
      k += gap_frames;
      clock_gettime(CLOCK_MONOTONIC, &t0);
      t0.tv_nsec -= static_cast<long>(0);
      pty.reopen();
      std::printf("device: %s\n", pty.device_path().c_str());
      std::fflush(stdout);
      send(encoder->preamble());
      // Re-base the schedule so frame k is due now.
      const auto back = static_cast<long long>(static_cast<double>(k) * period_ns);
      long long ns = static_cast<long long>(t0.tv_sec) * 1'000'000'000 + t0.tv_nsec - back;
      t0.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
      t0.tv_nsec = static_cast<long>(ns % 1'000'000'000);
    }
    send(encoder->encode(k, values));
  }
  // A reader that ends on silence (read_timeout_ms) sees the end of the
  // stream instead of a vanished device.
  const double linger_ms = o.num("linger-ms", 0);
  if (linger_ms > 0 && !g_stop) {
    timespec until{};
    clock_gettime(CLOCK_MONOTONIC, &until);
    const auto ns = static_cast<long long>(linger_ms * 1e6) + until.tv_nsec;
    until.tv_sec += static_cast<time_t>(ns / 1'000'000'000);
    until.tv_nsec = static_cast<long>(ns % 1'000'000'000);
    sleep_until(until);
  }
  if (unsent > 0) {
    std::fprintf(stderr, "emulator: %llu frames could not be written (no reader)\n",
                 static_cast<unsigned long long>(unsent));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const auto options = parse(argc, argv);
    if (options.has("help")) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    return run(options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "driftflow-serial-emulator: %s\n%s", e.what(), kUsage);
    return 2;
  }
}
