#pragma once
// Everything a serial_source node is configured with, in core types, plus
// the parsers for the textual parameter forms ("1,2,3", "AA55", "i16,f32").
// The mapping from driftflow::Params lives in plugin_params.cpp.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "binary_framer.hpp"
#include "sample_assembler.hpp"
#include "serial_capture.hpp"
#include "text_framer.hpp"

namespace driftflow {
class Params;
struct PluginInfo;
}  // namespace driftflow

namespace serial {

enum class Framing { kText, kBinary };

struct SourceConfig {
  CaptureConfig capture;
  Framing framing = Framing::kText;
  TextFramingConfig text;
  BinaryFramingConfig binary;
  AssemblerConfig assembler;
  std::string unit;
  std::string label;
  std::string report_file = "serial_stats.json";
  int poll_ms = 50;
};

// "1,2,3" (1-based) -> {0,1,2}. Throws std::invalid_argument naming `what`.
std::vector<std::size_t> parse_columns(std::string_view text, std::string_view what);
// "AA55" / "0xAA 0x55" / "aa:55" -> {0xAA, 0x55}.
std::vector<std::uint8_t> parse_hex_bytes(std::string_view text, std::string_view what);
// "i16,i16,f32" -> field types.
std::vector<FieldType> parse_fields(std::string_view text, std::string_view what);

std::unique_ptr<FrameParser> make_parser(const SourceConfig& config);

// Plugin side (plugin_params.cpp): description and Params -> SourceConfig.
driftflow::PluginInfo describe_serial_source();
SourceConfig source_config_from(const driftflow::Params& params);

}  // namespace serial
