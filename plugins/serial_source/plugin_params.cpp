// The parameters of serial_source: declaration (what `driftflow plugins
// serial_source` prints) and their mapping onto the core configuration.
#include <driftflow/description.hpp>
#include <driftflow/params.hpp>
#include <stdexcept>

#include "plugin_ports.hpp"
#include "source_config.hpp"

namespace serial {
namespace {

// Choices without a core enum, in the order the parameters list them.
enum class Delimiter { kComma, kSemicolon, kTab, kSpace };
constexpr char kDelimiterChars[] = {',', ';', '\t', ' '};
enum class Endian { kLittle, kBig };

}  // namespace

driftflow::PluginInfo describe_serial_source() {
  using namespace driftflow;
  PluginInfo info;
  info.name = "serial_source";
  info.version = "2.1.0";
  info.summary =
      "Reads a sensor stream from a serial port, pty, FIFO or file (text or binary frames)";
  info.ports = {port(kOut, "samples of the selected channels").unit_from_param("unit")};
  info.params = {
      param("device", ParamType::kString, "", "serial device, pty, FIFO or file, e.g. /dev/ttyUSB0")
          .require()
          .reads_file(),
      param("baud", ParamType::kInt, "115200", "baud rate (50 .. 4000000, termios rates)")
          .range(50, 4000000),
      param("data_bits", ParamType::kInt, "8", "data bits").range(5, 8),
      param("parity", ParamType::kString, "none", "parity").one_of({"none", "even", "odd"}),
      param("stop_bits", ParamType::kInt, "1", "stop bits").range(1, 2),
      param("flow_control", ParamType::kString, "none", "flow control")
          .one_of({"none", "rtscts", "xonxoff"}),
      param("exclusive", ParamType::kBool, "true", "TIOCEXCL: refuse a second reader of the port"),
      param("flush_on_open", ParamType::kBool, "true", "discard bytes queued before opening"),
      param("framing", ParamType::kString, "text", "text lines or binary frames")
          .one_of({"text", "binary"}),
      param("columns", ParamType::kString, "",
            "1-based fields to output, e.g. \"1,2,3\" (text default: 1; binary default: all)"),
      param("scale", ParamType::kDoubleList, "1", "factor per output channel (one value = all)"),
      param("unit", ParamType::kString, "", "unit of the scaled values, e.g. m/s^2"),
      param("label", ParamType::kString, "", "label carried by every batch (empty: none)"),
      param("sample_rate_hz", ParamType::kDouble, "100", "nominal sample rate of the device")
          .range(1e-6, 1e9),
      param("delimiter", ParamType::kString, "comma", "text: field separator")
          .one_of({"comma", "semicolon", "tab", "space"}),
      param("header", ParamType::kBool, "false", "text: the first line is a header"),
      param("counter_column", ParamType::kInt, "0",
            "text: 1-based field with a frame counter (0: none)")
          .range(0, 1024),
      param("counter_bits", ParamType::kInt, "32", "text: width of that counter in bits")
          .range(1, 64),
      param("max_line_length", ParamType::kInt, "1024", "text: longer lines are malformed")
          .range(8, 1 << 20),
      param("sync", ParamType::kString, "AA55", "binary: sync word in hex (1..8 bytes)"),
      param("fields", ParamType::kString, "i16,i16,i16", "binary: field types (i16, i32, f32)"),
      param("endian", ParamType::kString, "little",
            "binary: byte order of fields, counter, checksum")
          .one_of({"little", "big"}),
      param("counter_bytes", ParamType::kInt, "0",
            "binary: frame counter after the sync word (0,1,2,4)")
          .range(0, 4),
      param("checksum", ParamType::kString, "crc16", "binary: frame checksum, after the fields")
          .one_of({"none", "sum8", "xor8", "crc16", "crc32"}),
      param("checksum_begin", ParamType::kInt, "-1", "binary: first byte covered (-1: after sync)")
          .range(-1, 4096),
      param("checksum_end", ParamType::kInt, "-1",
            "binary: end (exclusive) of the range (-1: checksum)")
          .range(-1, 4096),
      param("timestamps", ParamType::kString, "host",
            "host: CLOCK_MONOTONIC at reception; counter: first frame + index / rate")
          .one_of({"host", "counter"}),
      param("batch_size", ParamType::kInt, "100", "samples per batch").range(1, 1 << 20),
      param("max_latency_ms", ParamType::kInt, "100", "send a partial batch after this long")
          .range(0, 3600000),
      param("reconnect", ParamType::kBool, "false", "reopen a vanished device (with backoff)"),
      param("reconnect_initial_ms", ParamType::kInt, "100", "first reconnect delay")
          .range(1, 3600000),
      param("reconnect_max_ms", ParamType::kInt, "5000", "longest reconnect delay")
          .range(1, 3600000),
      param("read_timeout_ms", ParamType::kInt, "0",
            "end the stream after this much silence (0: never)")
          .range(0, 86400000),
      param("max_bad_fraction", ParamType::kDouble, "0.5",
            "fail when more than this fraction of a window of bytes is garbage (1: never)")
          .range(0, 1),
      param("bad_window_bytes", ParamType::kInt, "1024", "window for max_bad_fraction")
          .range(64, 1 << 24),
      param("report_file", ParamType::kString, "serial_stats.json",
            "statistics file in the output folder (empty: none)")
          .writes_file(),
      param("poll_ms", ParamType::kInt, "50", "longest wait per produce() call (stop latency)")
          .range(1, 1000),
  };
  info.description =
      "Text framing: one sample per line (CR, LF or CRLF); malformed lines are counted and "
      "dropped.\n"
      "Binary framing: [sync][counter][fields][checksum]; resynchronizes on the sync word.\n"
      "A frame-counter jump is a gap: logged, listed in serial_stats.json, and visible as a jump\n"
      "of Batch.first_index. Writes serial_stats.json at end of stream, on error and on Ctrl-C.";
  // Creating the node reads the parameters and builds the frame parser,
  // which refuse what cannot work (an unsupported baud rate, an empty
  // checksum range): the same checks at validation, before any device opens.
  info.check_params = [](const Params& p) -> std::string {
    make_parser(source_config_from(p));
    return {};
  };
  return info;
}

// Parity, FlowControl, Framing, ChecksumKind and TimestampMode list their
// values in the order of the parameters' choices, so get_enum maps them.
SourceConfig source_config_from(const driftflow::Params& p) {
  using std::int64_t;
  SourceConfig c;
  auto& dev = c.capture.device;
  dev.path = p.get<std::string>("device");
  dev.baud = static_cast<unsigned>(p.get<int64_t>("baud"));
  dev.data_bits = static_cast<unsigned>(p.get<int64_t>("data_bits"));
  dev.parity = p.get_enum<Parity>("parity");
  dev.stop_bits = static_cast<unsigned>(p.get<int64_t>("stop_bits"));
  dev.flow = p.get_enum<FlowControl>("flow_control");
  dev.exclusive = p.get<bool>("exclusive");
  dev.flush_on_open = p.get<bool>("flush_on_open");
  if (!baud_constant(dev.baud)) {
    throw std::runtime_error("param baud: " + std::to_string(dev.baud) +
                             " is not a supported rate; use one of " + supported_baud_rates());
  }
  c.capture.reconnect = p.get<bool>("reconnect");
  c.capture.reconnect_initial_ms = static_cast<int>(p.get<int64_t>("reconnect_initial_ms"));
  c.capture.reconnect_max_ms = static_cast<int>(p.get<int64_t>("reconnect_max_ms"));
  if (c.capture.reconnect_max_ms < c.capture.reconnect_initial_ms) {
    throw std::runtime_error("param reconnect_max_ms must be >= reconnect_initial_ms");
  }
  c.capture.read_timeout_ms = static_cast<int>(p.get<int64_t>("read_timeout_ms"));
  c.capture.max_bad_fraction = p.get<double>("max_bad_fraction");
  c.capture.bad_window_bytes = static_cast<std::size_t>(p.get<int64_t>("bad_window_bytes"));

  const auto scale = p.get<std::vector<double>>("scale");
  // Empty columns is not a sentinel but the framing's own default.
  const auto cols = p.get<std::string>("columns");
  try {
    c.framing = p.get_enum<Framing>("framing");
    if (c.framing == Framing::kText) {
      auto& t = c.text;
      t.delimiter = kDelimiterChars[static_cast<std::size_t>(p.get_enum<Delimiter>("delimiter"))];
      t.columns = cols.empty() ? std::vector<std::size_t>{0} : parse_columns(cols, "param columns");
      t.scale = scale;
      t.header = p.get<bool>("header");
      if (const auto cc = p.get<int64_t>("counter_column"); cc > 0) {
        t.counter_column = static_cast<std::size_t>(cc - 1);
      }
      t.counter_bits = static_cast<unsigned>(p.get<int64_t>("counter_bits"));
      t.max_line_length = static_cast<std::size_t>(p.get<int64_t>("max_line_length"));
      validate(t);
    } else {
      auto& b = c.binary;
      b.sync = parse_hex_bytes(p.get<std::string>("sync"), "param sync");
      b.fields = parse_fields(p.get<std::string>("fields"), "param fields");
      if (!cols.empty()) b.columns = parse_columns(cols, "param columns");
      b.scale = scale;
      b.big_endian = p.get_enum<Endian>("endian") == Endian::kBig;
      b.counter_bytes = static_cast<std::size_t>(p.get<int64_t>("counter_bytes"));
      b.checksum = p.get_enum<ChecksumKind>("checksum");
      b.checksum_begin = static_cast<long>(p.get<int64_t>("checksum_begin"));
      b.checksum_end = static_cast<long>(p.get<int64_t>("checksum_end"));
      validate(b);
    }
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  c.assembler.sample_rate_hz = p.get<double>("sample_rate_hz");
  c.assembler.batch_size = static_cast<std::size_t>(p.get<int64_t>("batch_size"));
  c.assembler.max_latency_ns = p.get<int64_t>("max_latency_ms") * 1'000'000;
  c.assembler.timestamps = p.get_enum<TimestampMode>("timestamps");
  c.unit = p.get<std::string>("unit");
  c.label = p.get<std::string>("label");
  c.report_file = p.get<std::string>("report_file");
  c.poll_ms = static_cast<int>(p.get<int64_t>("poll_ms"));
  return c;
}

}  // namespace serial
