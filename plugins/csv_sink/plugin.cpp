// csv_sink: writes a stream as CSV (index, time, one column per channel).
// The index is written as an integer (100000, never 1e+05), so readers such
// as pandas type the column int64; time and values in the shortest form that
// reads back to the same double (-0 and 1e-300 included), so a
// file -> csv_sink round trip is exact.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <driftflow/plugin.hpp>
#include <driftflow/result_file.hpp>
#include <driftflow/text.hpp>
#include <driftflow/units.hpp>
#include <filesystem>
#include <stdexcept>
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
    if (fd_ >= 0) {
      write_pending();
      ::close(fd_);
      std::error_code ec;
      std::filesystem::rename(temp_, final_.string() + ".partial", ec);
    }
  }

  void on_batch(PortIndex, const Batch& batch, Context& ctx) override {
    // The engine keeps channels fixed for the stream, so the header of the
    // first batch fits every row.
    if (fd_ < 0) {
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
    if (fd_ < 0) {
      // No batch arrived: an empty stream still gives a header, of one column.
      open(1, "", ctx);
    }
    flush();
    // The contents are durable before the name says the file is complete:
    // a crash after the rename must not leave a final name on missing rows.
    // On failure fd_ stays open, and the destructor marks the file .partial.
    if (::fsync(fd_) != 0) {
      throw std::runtime_error("cannot sync " + temp_.string() + ": " + std::strerror(errno));
    }
    const int closed = ::close(fd_);
    fd_ = -1;
    if (closed != 0) throw write_error();
    std::error_code ec;
    std::filesystem::rename(temp_, final_, ec);
    if (ec) throw std::runtime_error("cannot rename " + temp_.string() + ": " + ec.message());
    ctx.log("wrote " + std::to_string(rows_) + " rows to " +
            driftflow::result_file_name(ctx.output_dir(), final_));
  }

  // A checkpoint: the rows so far are made durable in the .tmp file, and
  // its length saved; a restore cuts the file back to that length (rows
  // written after the checkpoint are written again by the resumed run) and
  // appends. The header and the unit conversions come from the stream's
  // first batch, which a resumed run does not see: they are saved too.
  bool can_checkpoint() const override { return true; }

  void save(StateWriter& out, Context&) override {
    out.flag(fd_ >= 0);
    if (fd_ < 0) return;  // nothing written yet: the resumed run starts the file
    flush();
    if (::fsync(fd_) != 0) {
      throw std::runtime_error("cannot sync " + temp_.string() + ": " + std::strerror(errno));
    }
    if (!directory_synced_) {
      // The file's entry in its folder must survive a crash as well.
      sync_directory(temp_.parent_path());
      directory_synced_ = true;
    }
    out.value<std::uint64_t>(written_);
    out.value<std::uint32_t>(channels_);
    out.value<std::uint64_t>(rows_);
    out.values(conversions_);
  }

  void restore(StateReader& in, Context& ctx) override {
    if (!in.flag("the file's opened flag")) {
      // This run starts the file, as the uninterrupted one did; what a run
      // that failed after the checkpoint kept of it must not stay beside it.
      locate(ctx);
      std::error_code ec;
      std::filesystem::remove(final_.string() + ".partial", ec);
      return;
    }
    const auto committed = in.value<std::uint64_t>();
    channels_ = in.value<std::uint32_t>();
    rows_ = in.value<std::uint64_t>();
    conversions_ = in.values<UnitConversion>();
    if (!conversions_.empty() && conversions_.size() != channels_) {
      throw std::runtime_error("saved state has " + std::to_string(conversions_.size()) +
                               " unit conversions for " + std::to_string(channels_) + " channels");
    }
    locate(ctx);
    // A run that failed after the checkpoint renamed the file to .partial
    // (the destructor): that is still the checkpoint's file, cut back below.
    const std::filesystem::path partial = final_.string() + ".partial";
    std::error_code ec;
    if (!std::filesystem::exists(temp_, ec) && std::filesystem::exists(partial, ec)) {
      std::filesystem::rename(partial, temp_, ec);
      if (ec) {
        throw std::runtime_error("cannot rename " + partial.string() + " back to " +
                                 temp_.string() + ": " + ec.message());
      }
      ctx.log("resuming " + temp_.string() + " from " + partial.string());
    }
    // A run killed after this sink had finished (its file renamed into
    // place in the staging folder, which only this run writes) but before
    // the run was published: that file is the checkpoint's too.
    const bool in_staging = final_.parent_path() == ctx.output_dir() ||
                            !std::filesystem::path(file_name_).is_absolute();
    if (in_staging && !std::filesystem::exists(temp_, ec) && std::filesystem::exists(final_, ec)) {
      std::filesystem::rename(final_, temp_, ec);
      if (ec) {
        throw std::runtime_error("cannot rename " + final_.string() + " back to " + temp_.string() +
                                 ": " + ec.message());
      }
      ctx.log("resuming " + temp_.string() + " from " + final_.string());
    }
    // Held here until the file is cut back: a restore that fails leaves the
    // file as it is (the destructor would rename it), for another attempt.
    const int fd = ::open(temp_.c_str(), O_WRONLY | O_CLOEXEC);
    const auto fail = [&](const std::string& why) {
      const std::string reason = why.empty() ? std::string(std::strerror(errno)) : why;
      if (fd >= 0) ::close(fd);
      return std::runtime_error("cannot resume " + temp_.string() + ", of which the checkpoint " +
                                "wrote " + std::to_string(committed) + " bytes: " + reason);
    };
    if (fd < 0) throw fail("");
    struct stat st {};
    if (::fstat(fd, &st) != 0) throw fail("");
    if (static_cast<std::uint64_t>(st.st_size) < committed) {
      throw fail("it has only " + std::to_string(st.st_size) + " bytes (changed since?)");
    }
    // Rows written after the checkpoint are written again by this run.
    if (::ftruncate(fd, static_cast<off_t>(committed)) != 0 ||
        ::lseek(fd, static_cast<off_t>(committed), SEEK_SET) < 0) {
      throw fail("");
    }
    fd_ = fd;
    written_ = committed;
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

  // final_ and temp_; the same paths in a resumed run (the same output folder).
  void locate(Context& ctx) {
    final_ = std::filesystem::path(file_name_).is_absolute() ? std::filesystem::path(file_name_)
                                                             : ctx.output_dir() / file_name_;
    temp_ = final_.string() + ".tmp";
  }

  void open(std::uint32_t channels, const std::string& label, Context& ctx) {
    locate(ctx);
    if (final_.has_parent_path()) std::filesystem::create_directories(final_.parent_path());
    fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd_ < 0) {
      throw std::runtime_error("cannot open " + temp_.string() +
                               " for writing: " + std::strerror(errno));
    }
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
    if (!write_pending()) throw write_error();
  }

  // Writes pending_ to fd_ (write() may take part of it at a time) and
  // empties it; false, with errno set, on failure, with what is still to
  // be written left in pending_ (so the destructor does not write a part
  // twice).
  bool write_pending() {
    std::size_t done = 0;
    bool ok = true;
    while (done < pending_.size()) {
      const ssize_t n = ::write(fd_, pending_.data() + done, pending_.size() - done);
      if (n < 0) {
        if (errno == EINTR) continue;
        ok = false;
        break;
      }
      done += static_cast<std::size_t>(n);
      written_ += static_cast<std::uint64_t>(n);
    }
    const int error = errno;
    pending_.erase(0, done);
    errno = error;
    return ok;
  }

  std::runtime_error write_error() const {
    return std::runtime_error("cannot write " + temp_.string() + " (disk full?)");
  }

  static void sync_directory(const std::filesystem::path& dir) {
    const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0 || ::fsync(fd) != 0) {
      const int error = errno;
      if (fd >= 0) ::close(fd);
      throw std::runtime_error("cannot sync folder " + dir.string() + ": " + std::strerror(error));
    }
    ::close(fd);
  }

  std::string file_name_;
  bool header_ = true;
  bool index_and_time_ = true;
  std::filesystem::path final_;
  std::filesystem::path temp_;
  // A file descriptor rather than a stream: a checkpoint needs fsync.
  int fd_ = -1;
  std::uint64_t written_ = 0;  // bytes in the file (pending_ not yet)
  bool directory_synced_ = false;
  std::string pending_;
  std::uint32_t channels_ = 1;
  std::uint64_t rows_ = 0;
  std::string unit_;
  std::vector<UnitConversion> conversions_;  // per channel; empty: as received
};

// The default file, named after the node: no other node may write it.
std::vector<driftflow::FileWritten> files_written(const Params& p) {
  if (!p.get<std::string>("report_file").empty()) return {};
  return {{p.node_name() + ".csv", "its default report_file, <node name>.csv"}};
}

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
  info.files_written = files_written;
  return info;
}

}  // namespace

DRIFTFLOW_PLUGIN(describe, [](const driftflow::Params& p) { return std::make_unique<CsvSink>(p); })
