// csv_sink: writes a stream as CSV (index, time, one column per channel).
// The index is written as an integer (100000, never 1e+05), so readers such
// as pandas type the column int64; time and values in the shortest form that
// reads back to the same double (-0 and 1e-300 included), so a
// file -> csv_sink round trip is exact.
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <driftflow/plugin.hpp>
#include <driftflow/text.hpp>
#include <driftflow/units.hpp>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

using namespace driftflow;

constexpr Input<Samples> kIn{"in"};

void append_number(std::string& out, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

void append_index(std::string& out, std::uint64_t index) {
  char buffer[24];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, index);
  out.append(buffer, result.ptr);
}

class CsvSink : public Node {
 public:
  explicit CsvSink(const Params& p) : file_name_(p.get<std::string>("report_file")) {
    if (file_name_.empty()) file_name_ = p.node_name() + ".csv";
    header_ = p.get<bool>("header");
    index_and_time_ = p.get<bool>("index_and_time");
    unit_ = p.get<std::string>("unit");
  }

  ~CsvSink() override {
    // The graph failed before finish(): keep what was written, clearly marked.
    if (out_.is_open()) {
      out_.write(pending_.data(), static_cast<std::streamsize>(pending_.size()));
      out_.close();
      std::error_code ec;
      std::filesystem::rename(temp_, final_.string() + ".partial", ec);
    }
  }

  void on_batch(PortIndex, const Batch& batch, Context& ctx) override {
    // The engine keeps channels fixed for the stream, so the header of the
    // first batch fits every row.
    if (!out_.is_open()) {
      open(batch.channels(), batch.label(), ctx);
      convert_from(batch.unit(), ctx);
    }
    const auto values = batch.values();
    const double rate = batch.sample_rate_hz();
    const double t0 = static_cast<double>(batch.first_timestamp_ns()) * 1e-9;
    const std::size_t samples = batch.samples();
    for (std::size_t i = 0; i < samples; ++i) {
      if (index_and_time_) {
        append_index(pending_, batch.first_index() + i);
        pending_ += ',';
        append_number(pending_, rate > 0 ? t0 + static_cast<double>(i) / rate : t0);
      }
      for (std::size_t c = 0; c < channels_; ++c) {
        if (index_and_time_ || c > 0) pending_ += ',';
        const double value = values[i * channels_ + c];
        append_number(pending_, conversions_.empty() ? value : conversions_[c].apply(value));
      }
      pending_ += '\n';
    }
    rows_ += samples;
    if (pending_.size() > (1u << 16)) flush();
  }

  void finish(Context& ctx) override {
    if (!out_.is_open()) {
      // No batch arrived: an empty stream still gives a header, of one column.
      open(1, "", ctx);
    }
    flush();
    out_.close();
    if (!out_) throw std::runtime_error("cannot write " + temp_.string() + " (disk full?)");
    std::error_code ec;
    std::filesystem::rename(temp_, final_, ec);
    if (ec) throw std::runtime_error("cannot rename " + temp_.string() + ": " + ec.message());
    ctx.log("wrote " + std::to_string(rows_) + " rows to " + final_.string());
  }

 private:
  // Validation has checked that every channel converts to unit_ (its port
  // declares converts_to), so a missing conversion here is a broken contract.
  void convert_from(const std::string& stream_unit, Context& ctx) {
    if (unit_.empty()) return;
    auto units = split_units(stream_unit);
    if (units.empty()) {
      throw std::runtime_error("the stream carries no unit, so its values cannot be written in '" +
                               unit_ + "'");
    }
    if (units.size() == 1) units.assign(channels_, units.front());
    if (units.size() != channels_) {
      throw std::runtime_error("the stream's unit '" + stream_unit + "' gives " +
                               std::to_string(units.size()) + " units for " +
                               std::to_string(channels_) + " channels");
    }
    for (std::uint32_t c = 0; c < channels_; ++c) {
      const auto conversion = unit_conversion(units[c], unit_);
      if (!conversion) {
        throw std::runtime_error("channel " + std::to_string(c + 1) + " in '" + units[c] +
                                 "' does not convert to '" + unit_ + "'");
      }
      conversions_.push_back(*conversion);
      if (c == 0 || units[c] != units[c - 1]) {
        ctx.log("values written in " + unit_ + ": " + units[c] + " x " +
                shortest_text(conversion->multiply) + " / " + shortest_text(conversion->divide));
      }
    }
  }

  void open(std::uint32_t channels, const std::string& label, Context& ctx) {
    final_ = std::filesystem::path(file_name_).is_absolute() ? std::filesystem::path(file_name_)
                                                             : ctx.output_dir() / file_name_;
    if (final_.has_parent_path()) std::filesystem::create_directories(final_.parent_path());
    temp_ = final_.string() + ".tmp";
    out_.open(temp_, std::ios::binary | std::ios::trunc);
    if (!out_) throw std::runtime_error("cannot open " + temp_.string() + " for writing");
    channels_ = channels;
    if (header_) {
      if (index_and_time_) pending_ += "index,time_s";
      const std::string base = label.empty() ? "value" : label;
      for (std::size_t c = 0; c < channels_; ++c) {
        if (index_and_time_ || c > 0) pending_ += ',';
        // Appended piecewise, not `"_" + std::string&&`: at -O3 GCC 12 reports a
        // false -Wrestrict overlap in that operator+, a known GCC 12 bug.
        std::string name = base;
        if (channels_ > 1) {
          name += '_';
          name += std::to_string(c + 1);
        }
        // A label with a comma, quote or line break stays one field (RFC 4180).
        pending_ += driftflow::csv_field(name);
      }
      pending_ += '\n';
    }
  }

  void flush() {
    out_.write(pending_.data(), static_cast<std::streamsize>(pending_.size()));
    if (!out_) throw std::runtime_error("cannot write " + temp_.string() + " (disk full?)");
    pending_.clear();
  }

  std::string file_name_;
  bool header_ = true;
  bool index_and_time_ = true;
  std::filesystem::path final_;
  std::filesystem::path temp_;
  std::ofstream out_;
  std::string pending_;
  std::uint32_t channels_ = 1;
  std::uint64_t rows_ = 0;
  std::string unit_;
  std::vector<UnitConversion> conversions_;  // per channel; empty: as received
};

PluginInfo describe() {
  PluginInfo info;
  info.name = "csv_sink";
  info.version = "2.0.0";
  info.summary = "Writes a stream as CSV: index, time_s, one column per channel";
  info.ports = {port(kIn, "stream to write").converts_to_unit_of("unit")};
  info.params = {
      param("report_file", ParamType::kString, "",
            "output file, relative to the output folder (default <node name>.csv)")
          .writes_file(),
      param("header", ParamType::kBool, "true", "write a header row"),
      param("index_and_time", ParamType::kBool, "true",
            "write the index and time_s columns before the values"),
      param("unit", ParamType::kString, "",
            "write the values in this unit (e.g. mg), converted from the stream's unit of the "
            "same class; empty: as received"),
  };
  info.description =
      "  The file is written as <report_file>.tmp and renamed at end of stream; if the graph\n"
      "  fails first, what was written is kept as <report_file>.partial.";
  return info;
}

}  // namespace

DRIFTFLOW_PLUGIN(describe, [](const driftflow::Params& p) { return std::make_unique<CsvSink>(p); })
