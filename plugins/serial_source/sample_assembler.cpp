#include "sample_assembler.hpp"

#include <cmath>
#include <stdexcept>

namespace serial {

SampleAssembler::SampleAssembler(AssemblerConfig config, BatchHandler& handler)
    : config_(config), handler_(handler), detector_(config.counter_bits) {
  if (config_.channels == 0) throw std::invalid_argument("sample assembler: channels must be >= 1");
  if (config_.batch_size == 0) throw std::invalid_argument("batch_size must be >= 1");
  if (!(config_.sample_rate_hz > 0)) throw std::invalid_argument("sample_rate_hz must be > 0");
  values_.reserve(config_.batch_size * config_.channels);
}

std::int64_t SampleAssembler::timestamp_of(std::uint64_t index) const {
  const double dt = static_cast<double>(index - anchor_index_) * 1e9 / config_.sample_rate_hz;
  return anchor_ns_ + static_cast<std::int64_t>(std::llround(dt));
}

void SampleAssembler::report_gap(std::uint64_t missing, bool estimated, const char* cause) {
  if (missing == 0) return;
  flush();  // batches stay contiguous; the next first_index shows the jump
  Gap gap{next_index_, missing, estimated, cause};
  ++stats_.gaps;
  stats_.missing_samples += missing;
  if (stats_.recorded.size() < config_.max_recorded_gaps) stats_.recorded.push_back(gap);
  handler_.on_gap(gap);
  next_index_ += missing;
}

const char* SampleAssembler::outage_cause() const {
  if (!reconnected_) return "counter";
  return resumed_ ? "resume" : "reconnect";
}

void SampleAssembler::on_frame(std::span<const double> values,
                               std::optional<std::uint64_t> counter) {
  if (values.size() != config_.channels) return;  // cannot happen with a consistent parser
  bool reanchor = !any_frame_;
  bool counted = false;
  if (counter && config_.counter_bits != 0) {
    const auto step = detector_.observe(*counter);
    if (step.discontinuity) {
      ++stats_.counter_discontinuities;
      reanchor = true;
    } else if (any_frame_) {
      counted = true;
      report_gap(step.missing, false, outage_cause());
    }
  }
  if (reconnected_ && any_frame_ && !counted) {
    // No trustworthy counter: estimate the outage from the host clock.
    const double frames =
        static_cast<double>(rx_ns_ - last_frame_rx_) * 1e-9 * config_.sample_rate_hz;
    const auto missing = frames > 1.5 ? static_cast<std::uint64_t>(std::llround(frames) - 1) : 0;
    report_gap(missing, true, outage_cause());
    reanchor = true;
  }
  reconnected_ = false;
  resumed_ = false;
  if (reanchor) {
    anchor_index_ = next_index_;
    anchor_ns_ = rx_ns_;
  }
  if (values_.empty()) {
    batch_first_index_ = next_index_;
    batch_first_rx_ = rx_ns_;
    batch_first_ts_ =
        config_.timestamps == TimestampMode::kHost ? rx_ns_ : timestamp_of(next_index_);
  }
  values_.insert(values_.end(), values.begin(), values.end());
  ++next_index_;
  ++stats_.samples_out;
  any_frame_ = true;
  last_frame_rx_ = rx_ns_;
  if (values_.size() >= config_.batch_size * config_.channels) flush();
}

void SampleAssembler::tick(std::int64_t now_ns) {
  if (!values_.empty() && now_ns - batch_first_rx_ >= config_.max_latency_ns) flush();
}

std::int64_t SampleAssembler::pending_deadline_ns() const {
  return values_.empty() ? -1 : batch_first_rx_ + config_.max_latency_ns;
}

void SampleAssembler::flush() {
  if (values_.empty()) return;
  handler_.on_batch({values_, config_.channels, batch_first_index_, batch_first_ts_});
  values_.clear();
}

}  // namespace serial
