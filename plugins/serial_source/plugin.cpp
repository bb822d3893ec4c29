// serial_source: reads a sensor stream from a serial port (termios, raw,
// exclusive) or from a file / FIFO, in text or binary framing, and emits
// batches of the selected channels. The work is in the core
// (serial_capture.hpp and the framers); this file maps parameters and
// batches.
#include <algorithm>
#include <driftflow/plugin.hpp>
#include <driftflow/result_file.hpp>
#include <driftflow/state_buffer.hpp>
#include <filesystem>
#include <memory>
#include <stdexcept>

#include "binary_framer.hpp"
#include "capture_report.hpp"
#include "plugin_ports.hpp"
#include "serial_capture.hpp"
#include "source_config.hpp"
#include "text_framer.hpp"

namespace {

class BatchEmitter final : public serial::BatchHandler {
 public:
  BatchEmitter(double rate, std::string unit, std::string label)
      : rate_(rate), unit_(std::move(unit)), label_(std::move(label)) {}
  void bind(driftflow::Context& ctx) { ctx_ = &ctx; }

  void on_batch(const serial::BatchView& view) override {
    const auto channels = static_cast<std::uint32_t>(view.channels);
    driftflow::OutputBatch batch =
        ctx_->allocate(serial::kOut, view.values.size() / view.channels, channels);
    batch.set_sample_rate_hz(rate_);
    batch.set_first_index(view.first_index);
    batch.set_first_timestamp_ns(view.first_timestamp_ns);
    batch.set_unit(unit_);
    batch.set_label(label_);
    // The assembler reuses its buffer for the next batch, so the values are
    // copied once, into the pooled batch.
    std::copy(view.values.begin(), view.values.end(), batch.values().begin());
    ctx_->emit(serial::kOut, std::move(batch));
  }
  void on_gap(const serial::Gap& gap) override {
    if (++gaps_logged_ > kMaxGapLines) {
      if (gaps_logged_ == kMaxGapLines + 1) ctx_->log("further gaps: see serial_stats.json");
      return;
    }
    ctx_->log("gap: " + std::to_string(gap.missing) + (gap.estimated ? " (estimated)" : "") +
              " samples missing at index " + std::to_string(gap.index) + " (" + gap.cause + ")");
  }
  void on_notice(const std::string& line) override { ctx_->log(line); }

 private:
  static constexpr int kMaxGapLines = 20;
  double rate_;
  std::string unit_, label_;
  driftflow::Context* ctx_ = nullptr;
  int gaps_logged_ = 0;
};

class SerialSource final : public driftflow::Node {
 public:
  explicit SerialSource(const driftflow::Params& params)
      : config_(serial::source_config_from(params)),
        emitter_(config_.assembler.sample_rate_hz, config_.unit, config_.label) {}

  bool produce(driftflow::Context& ctx) override {
    emitter_.bind(ctx);
    try {
      if (!capture_) {
        capture_ = std::make_unique<serial::SerialCapture>(
            config_.capture, serial::make_parser(config_), config_.assembler, emitter_);
        if (restored_) {
          driftflow::StateBytesReader saved(restored_->bytes());
          capture_->restore(saved);
          restored_.reset();
          ctx.log("resumed the capture at stream index " +
                  std::to_string(capture_->stats().gaps.samples_out +
                                 capture_->stats().gaps.missing_samples) +
                  "; what the device sent meanwhile is reported as a gap");
        }
      }
      if (ctx.stop_requested()) {
        capture_->stop("stop requested");
        return false;
      }
      return capture_->step(config_.poll_ms);
    } catch (const serial::SerialError& e) {
      write_stats(ctx);  // the counts up to the failure are evidence too
      throw std::runtime_error(e.what());
    }
  }

  // A live device resumes as after a reconnect: the stream index goes on,
  // and what the sensor sent while no one read it is a reported gap. A
  // regular file would be read again from its start: refused.
  bool can_checkpoint() const override {
    std::error_code ec;
    return !std::filesystem::is_regular_file(config_.capture.device.path, ec);
  }
  void save(driftflow::StateWriter& out, driftflow::Context& /*ctx*/) override {
    out.flag(capture_ != nullptr);
    if (capture_) capture_->save(out);
  }
  // Kept until the device is opened (at the first produce()).
  void restore(driftflow::StateReader& in, driftflow::Context& /*ctx*/) override {
    if (!in.flag("the capture's opened flag")) return;
    restored_ = std::make_unique<driftflow::StateBuffer>();
    std::vector<std::byte> rest(in.remaining());
    in.read(rest);
    restored_->write(rest);
  }

  void finish(driftflow::Context& ctx) override {
    emitter_.bind(ctx);
    if (capture_) capture_->stop("stop requested");  // no-op when the stream already ended
    write_stats(ctx);
  }

 private:
  void write_stats(driftflow::Context& ctx) {
    if (stats_written_ || !capture_) return;
    stats_written_ = true;
    const auto stats = capture_->stats();
    ctx.log(serial::stats_summary(stats));
    if (!config_.report_file.empty()) {
      driftflow::write_file_atomically(ctx.output_dir() / config_.report_file,
                                       serial::stats_to_json(stats, config_.capture.device.path));
    }
  }

  serial::SourceConfig config_;
  BatchEmitter emitter_;
  std::unique_ptr<serial::SerialCapture> capture_;
  std::unique_ptr<driftflow::StateBuffer> restored_;
  bool stats_written_ = false;
};

}  // namespace

DRIFTFLOW_PLUGIN(serial::describe_serial_source,
                 [](const driftflow::Params& p) { return std::make_unique<SerialSource>(p); })
