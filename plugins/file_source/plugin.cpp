// file_source: replays a recording (delimiter-separated text or raw
// little-endian binary) as a Batch stream, as fast as possible or at the
// declared rate.

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <driftflow/plugin.hpp>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "binary_reader.hpp"
#include "csv_reader.hpp"
#include "file_identity.hpp"

namespace {

using namespace driftflow;
using file_source::BinaryReader;
using file_source::confirm_same_file;
using file_source::CsvOptions;
using file_source::CsvPosition;
using file_source::CsvReader;
using file_source::CsvRow;
using file_source::expect_same_file;
using file_source::FileIdentity;
using file_source::identify_path;

constexpr Output<Samples> kOut{"out"};

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream items(text);
  std::string item;
  while (std::getline(items, item, ',')) {
    const auto first = item.find_first_not_of(' ');
    const auto last = item.find_last_not_of(' ');
    if (first != std::string::npos) out.push_back(item.substr(first, last - first + 1));
  }
  return out;
}

char delimiter_of(const std::string& name) {
  if (name == "comma") return ',';
  if (name == "semicolon") return ';';
  if (name == "tab") return '\t';
  if (name == "space") return ' ';
  return 0;
}

// A batch holds batch_size x channels doubles: both in range still make
// 2^30 of them (8 GiB for a file of a few bytes). 2^24 values (128 MiB)
// is far above what any batch needs to reach full speed.
constexpr std::int64_t kMaxBatchValues = std::int64_t{1} << 24;

// A text record's columns: 1-based numbers or header names, none empty.
// Checked here so that `validate` refuses what reading the file would.
std::string columns_problem(const std::string& text) {
  const std::string said = "parameter 'columns' (" + text + "): ";
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = text.find(',', start);
    const std::string item = text.substr(start, end == std::string::npos ? end : end - start);
    const auto first = item.find_first_not_of(' ');
    if (first == std::string::npos) {
      return said + "an empty entry; give 1-based column numbers or header names, like \"1,2,3\"";
    }
    const std::string trimmed = item.substr(first, item.find_last_not_of(' ') - first + 1);
    double number = 0;
    const auto [stop, ec] =
        std::from_chars(trimmed.data(), trimmed.data() + trimmed.size(), number);
    if (ec == std::errc() && stop == trimmed.data() + trimmed.size() &&
        (number < 1 || number != std::floor(number))) {
      return said + "'" + trimmed + "' is not a 1-based column number (the first column is 1)";
    }
    if (end == std::string::npos) return {};
    start = end + 1;
  }
}

std::string check_params(const Params& p) {
  if (p.get<std::string>("format") == "csv") {
    if (std::string why = columns_problem(p.get<std::string>("columns")); !why.empty()) return why;
  }
  const std::int64_t batch = p.get<std::int64_t>("batch_size");
  const std::int64_t channels =
      p.get<std::string>("format") == "csv" ? 1 : p.get<std::int64_t>("channels");
  if (batch * channels <= kMaxBatchValues) return {};
  return "batch_size " + std::to_string(batch) + " x channels " + std::to_string(channels) + " = " +
         std::to_string(batch * channels) + " values per batch, more than " +
         std::to_string(kMaxBatchValues) + " (128 MiB): lower batch_size";
}

class FileSource : public Node {
 public:
  explicit FileSource(const Params& p)
      : path_(checked(p).get<std::string>("path")),
        rate_(p.get<double>("sample_rate_hz")),
        unit_(p.get<std::string>("unit")),
        label_(p.get<std::string>("label")),
        batch_size_(static_cast<std::size_t>(p.get<std::int64_t>("batch_size"))),
        realtime_(p.get<bool>("realtime")),
        allow_empty_(p.get<bool>("allow_empty")),
        time_tolerance_(p.get<double>("time_tolerance")),
        nonuniform_is_error_(p.get<std::string>("on_nonuniform") == "error") {
    // A pipe or a device cannot be read again from a position.
    std::error_code ec;
    seekable_ = std::filesystem::is_regular_file(path_, ec);
    // The identity a checkpoint saves (and a resume compares) is taken
    // here, once; the readers then open the path themselves, and the path
    // must still name the same file (device and inode) after they did.
    if (seekable_) identity_ = identify_path(path_);
    open_readers(p);
    if (seekable_) confirm_same_file(path_, identity_);
  }

  bool produce(Context& ctx) override {
    OutputBatch batch;
    std::size_t got = 0;
    if (csv_) {
      values_.clear();
      rows_.clear();
      got = csv_->read(batch_size_, values_, &rows_);
      if (got == 0) {
        at_end_ = true;
        return false;
      }
      batch = ctx.allocate(kOut, got, static_cast<std::uint32_t>(csv_->channels()));
      std::copy(values_.begin(), values_.end(), batch.values().begin());
      if (time_column_given_) check_uniform(ctx);
    } else {
      // Binary samples are read straight into the batch.
      batch = ctx.allocate(kOut, batch_size_, channels_);
      got = binary_->read(batch.values());
      if (got == 0) {
        at_end_ = true;
        return false;
      }
      batch.shrink(got);
    }
    batch.set_sample_rate_hz(rate_);
    batch.set_first_index(next_index_);
    const double t0 = !time_column_given_ || rows_.empty()
                          ? static_cast<double>(next_index_) / rate_
                          : rows_.front().time;
    batch.set_first_timestamp_ns(static_cast<std::int64_t>(std::llround(t0 * 1e9)));
    batch.set_unit(unit_);
    batch.set_label(label_);
    if (realtime_) {
      const std::size_t due = pace(got, ctx);
      if (due < got) {
        if (due > 0) {
          batch.shrink(due);
          ctx.emit(kOut, std::move(batch));
          next_index_ += due;
        }
        return false;
      }
    }
    ctx.emit(kOut, std::move(batch));
    next_index_ += got;
    return true;
  }

  // A checkpoint holds the position after the last batch emitted (the
  // sample index, and the byte offset with what the text reader learned
  // from the header), the time-step check's state, and the file's
  // identity. The pacing clock is not saved: a paced replay goes on from
  // the resume at the declared rate, on the same batch grid.
  bool can_checkpoint() const override { return seekable_; }

  void save(StateWriter& out, Context&) override {
    out.value<std::uint64_t>(next_index_);
    out.flag(at_end_);
    out.flag(have_previous_time_);
    out.value<double>(previous_time_);
    out.value<std::uint64_t>(nonuniform_steps_);
    out.value<std::uint64_t>(identity_.device);
    out.value<std::uint64_t>(identity_.inode);
    out.value<std::uint64_t>(identity_.size);
    out.value<std::int64_t>(identity_.modified_ns);
    out.value<std::uint64_t>(identity_.head_hash);
    if (csv_) {
      const CsvPosition at = csv_->position();
      out.value<std::uint64_t>(at.offset);
      out.value<std::uint64_t>(at.line);
      out.value<std::uint64_t>(at.malformed);
      out.value<char>(at.delimiter);
      out.flag(at.started);
      out.values(at.column_index);
      out.text(at.header_text);
    }
  }

  void restore(StateReader& in, Context&) override {
    next_index_ = in.value<std::uint64_t>();
    at_end_ = in.flag("the end-of-file flag");
    have_previous_time_ = in.flag("the previous-time flag");
    previous_time_ = in.value<double>();
    nonuniform_steps_ = in.value<std::uint64_t>();
    FileIdentity id;
    id.device = in.value<std::uint64_t>();
    id.inode = in.value<std::uint64_t>();
    id.size = in.value<std::uint64_t>();
    id.modified_ns = in.value<std::int64_t>();
    id.head_hash = in.value<std::uint64_t>();
    if (csv_) {
      CsvPosition at;
      at.offset = in.value<std::uint64_t>();
      at.line = static_cast<std::size_t>(in.value<std::uint64_t>());
      at.malformed = static_cast<std::size_t>(in.value<std::uint64_t>());
      at.delimiter = in.value<char>();
      at.started = in.flag("the header-read flag");
      at.column_index = in.values<std::size_t>();
      at.header_text = in.text();
      expect_same_file(path_, id, identity_, at.offset);
      csv_->seek(at);
    } else {
      expect_same_file(path_, id, identity_, next_index_ * binary_->sample_bytes());
      binary_->seek(next_index_);
    }
  }

  void finish(Context& ctx) override {
    // Stopped before the end of the file (Ctrl-C, SIGTERM): said, so that
    // no one takes the results for those of the whole record.
    if (stopped_ || (!at_end_ && ctx.stop_requested())) {
      const std::string stopped =
          "replay stopped after " + std::to_string(next_index_) +
          (binary_ ? " of " + std::to_string(binary_->total_samples()) : std::string()) +
          " samples";
      ctx.log(path_ + ": " + stopped + " (stop requested before the end of the file)");
      ctx.mark_partial(path_ + ": " + stopped);
      return;
    }
    if (next_index_ == 0 && !allow_empty_) {
      throw std::runtime_error(path_ +
                               ": no samples (empty file or header only); "
                               "set allow_empty: true if that is expected");
    }
    std::ostringstream line;
    line << path_ << ": " << next_index_ << " samples";
    // A first line without any number was read as the column names: said,
    // since it may have been a malformed sample (skip_lines says otherwise).
    if (csv_ && csv_->guessed_header_line() > 0) {
      line << ", line " << csv_->guessed_header_line() << " read as the column names ('"
           << csv_->guessed_header() << "')";
    }
    if (csv_ && csv_->malformed_rows() > 0) {
      line << ", " << csv_->malformed_rows() << " malformed rows skipped (on_error: skip)";
    }
    if (nonuniform_steps_ > 0) {
      line << ", " << nonuniform_steps_ << " time steps off the nominal 1/" << rate_
           << " s by more than " << time_tolerance_ * 100 << "%";
    }
    ctx.log(line.str());
  }

 private:
  void open_readers(const Params& p) {
    const std::string& format = p.get<std::string>("format");
    // A folder opens as an empty stream (and read as "no samples").
    std::error_code ignored;
    if (std::filesystem::is_directory(path_, ignored))
      throw std::runtime_error(path_ + ": is a folder, not a record");
    if (format == "csv") {
      text_.open(path_, std::ios::binary);
      if (!text_) throw std::runtime_error(path_ + ": cannot open file: " + std::strerror(errno));
      CsvOptions options;
      options.delimiter = delimiter_of(p.get<std::string>("delimiter"));
      options.skip_lines = static_cast<std::size_t>(p.get<std::int64_t>("skip_lines"));
      options.header_line = static_cast<std::size_t>(p.get<std::int64_t>("header_line"));
      options.columns = split_list(p.get<std::string>("columns"));
      options.skip_malformed = p.get<std::string>("on_error") == "skip";
      options.time_column = p.get<std::int64_t>("time_column") - 1;
      time_column_given_ = options.time_column >= 0;
      csv_ = std::make_unique<CsvReader>(text_, path_, options);
    } else {
      channels_ = static_cast<std::uint32_t>(p.get<std::int64_t>("channels"));
      binary_ =
          std::make_unique<BinaryReader>(path_,
                                         format == "f32" ? file_source::SampleFormat::kFloat32
                                                         : file_source::SampleFormat::kFloat64,
                                         channels_);
      return;
    }
    values_.reserve(batch_size_ * 8);
  }

  void check_uniform(Context& ctx) {
    const double nominal = 1.0 / rate_;
    for (const CsvRow& row : rows_) {
      if (have_previous_time_) {
        const double step = row.time - previous_time_;
        if (std::abs(step - nominal) > time_tolerance_ * nominal) {
          ++nonuniform_steps_;
          if (nonuniform_is_error_) {
            std::ostringstream what;
            what << path_ << ":" << row.line << ": time step " << step << " s differs from 1/"
                 << "sample_rate_hz = " << nominal << " s by more than " << time_tolerance_ * 100
                 << "% (time_tolerance): the record is not uniformly sampled; resample it, "
                    "or set on_nonuniform: warn to treat it as uniform anyway";
            throw std::runtime_error(what.str());
          }
          if (nonuniform_steps_ == 1) {
            ctx.log("warning: non-uniform time steps (first at line " + std::to_string(row.line) +
                    "); treated as uniform at the nominal rate");
          }
        }
      }
      previous_time_ = row.time;
      have_previous_time_ = true;
    }
  }

  // Replays at the declared rate: sleeps until the batch's last sample is
  // due, in slices of at most 50 ms so that a stop request (Ctrl-C) takes
  // effect at once even when a batch spans minutes (1024 samples at 10 Hz).
  // Returns how many of the batch's `count` samples are due: all of them,
  // or, when stopped first, those whose time had come.
  std::size_t pace(std::size_t count, const Context& ctx) {
    using Clock = std::chrono::steady_clock;
    // The clock of sample 0. After a restore it is set so that the next
    // sample is due now: the replay goes on at the declared rate from the
    // resume, without rushing to catch up with the time it was down.
    if (!start_) {
      start_ = Clock::now() -
               std::chrono::duration_cast<Clock::duration>(
                   std::chrono::duration<double>(static_cast<double>(next_index_) / rate_));
    }
    const auto due = std::chrono::time_point_cast<Clock::duration>(
        *start_ + std::chrono::duration<double>(static_cast<double>(next_index_ + count) / rate_));
    while (Clock::now() < due) {
      if (ctx.stop_requested()) {
        stopped_ = true;
        const double elapsed = std::chrono::duration<double>(Clock::now() - *start_).count();
        const double done = std::floor(elapsed * rate_) - static_cast<double>(next_index_);
        return static_cast<std::size_t>(std::clamp(done, 0.0, static_cast<double>(count)));
      }
      std::this_thread::sleep_until(std::min(due, Clock::now() + std::chrono::milliseconds(50)));
    }
    return count;
  }

  std::string path_;
  double rate_;
  std::string unit_;
  std::string label_;
  std::size_t batch_size_;
  bool realtime_;
  bool stopped_ = false;  // a stop request ended a paced replay early
  bool at_end_ = false;   // the whole file was read
  bool allow_empty_;
  double time_tolerance_;
  bool nonuniform_is_error_;
  std::ifstream text_;
  std::unique_ptr<CsvReader> csv_;
  std::unique_ptr<BinaryReader> binary_;
  std::uint32_t channels_ = 1;  // binary
  std::vector<double> values_;  // text: one batch as parsed
  std::vector<CsvRow> rows_;
  std::uint64_t next_index_ = 0;
  bool time_column_given_ = false;
  static const Params& checked(const Params& p) {
    if (const std::string why = check_params(p); !why.empty()) throw std::invalid_argument(why);
    return p;
  }

  bool seekable_ = false;  // a regular file: a checkpoint can go on from a position
  FileIdentity identity_;  // seekable: the file as opened at the start
  bool have_previous_time_ = false;
  double previous_time_ = 0;
  std::uint64_t nonuniform_steps_ = 0;
  std::optional<std::chrono::steady_clock::time_point> start_;
};

PluginInfo describe() {
  PluginInfo info;
  info.name = "file_source";
  info.version = "2.0.1";  // 2.0.1: the checkpoint notes the inode
  info.check_params = check_params;
  info.summary = "Replays a recorded file (CSV/text or raw f32/f64) as a sample stream";
  info.ports = {port(kOut, "the selected columns, one channel each").unit_from_param("unit")};
  info.params = {
      param("path", ParamType::kString, "", "file to read").require().reads_file(),
      param("format", ParamType::kString, "csv",
            "csv: delimiter-separated text; f32/f64: raw little-endian binary, interleaved")
          .one_of({"csv", "f32", "f64"}),
      param("columns", ParamType::kString, "1",
            "text: comma-separated 1-based column numbers or header names, one channel each"),
      param("delimiter", ParamType::kString, "auto",
            "text: field separator; auto picks ; , tab or blanks from the first data line")
          .one_of({"auto", "comma", "semicolon", "tab", "space"}),
      param("skip_lines", ParamType::kInt, "0",
            "text: header lines to skip; with 0, a first line without any number is read as "
            "the column names (the log says so)")
          .range(0, 1e6),
      param("header_line", ParamType::kInt, "0",
            "text: 1-based line (among the skipped ones) that names the columns; 0: none")
          .range(0, 1e6),
      param("time_column", ParamType::kInt, "0",
            "text: 1-based column of time stamps in seconds; when given, steps are checked "
            "against 1/sample_rate_hz; 0: none")
          .range(0, 1e6),
      param("time_tolerance", ParamType::kDouble, "0.05",
            "allowed relative deviation of a time step from 1/sample_rate_hz")
          .range(0, 1e6),
      param("on_nonuniform", ParamType::kString, "error",
            "what a time step outside the tolerance does: error, or warn and go on")
          .one_of({"error", "warn"}),
      param("on_error", ParamType::kString, "error",
            "text: a malformed row is an error (file:line), or skipped and counted")
          .one_of({"error", "skip"}),
      param("channels", ParamType::kInt, "1", "binary: interleaved channels").range(1, 1024),
      param("sample_rate_hz", ParamType::kDouble, "100", "sample rate of the record")
          .range(1e-9, 1e12),
      param("unit", ParamType::kString, "", "unit of the values, e.g. m/s^2"),
      param("label", ParamType::kString, "", "label carried by every batch"),
      param("batch_size", ParamType::kInt, "1024", "samples per message").range(1, 1 << 20),
      param("realtime", ParamType::kBool, "false",
            "replay at sample_rate_hz instead of as fast as possible"),
      param("allow_empty", ParamType::kBool, "false",
            "accept a file without samples (otherwise an error)"),
  };
  return info;
}

}  // namespace

DRIFTFLOW_PLUGIN(describe,
                 [](const driftflow::Params& p) { return std::make_unique<FileSource>(p); })
