// A capture's checkpoint state. Everything that decides the next sample's
// index and timestamp is saved, with the batch in progress (its samples
// were received and belong to the checkpoint), the gap record and the
// counts the capture report lists.
#include <driftflow/state.hpp>
#include <stdexcept>

#include "sample_assembler.hpp"
#include "serial_capture.hpp"

namespace serial {
void SampleAssembler::save(driftflow::StateWriter& out) const {
  out.value<std::uint64_t>(config_.channels);
  out.values(values_);
  out.value(next_index_);
  out.value(batch_first_index_);
  out.value(batch_first_ts_);
  out.value(batch_first_rx_);
  out.value(last_frame_rx_);
  out.flag(any_frame_);
  out.value(anchor_index_);
  out.value(anchor_ns_);
  const auto last = detector_.last();
  out.flag(last.has_value());
  out.value<std::uint64_t>(last.value_or(0));
  out.value(stats_.gaps);
  out.value(stats_.missing_samples);
  out.value(stats_.counter_discontinuities);
  out.value(stats_.samples_out);
  out.value<std::uint64_t>(stats_.recorded.size());
  for (const auto& gap : stats_.recorded) {
    out.value(gap.index);
    out.value(gap.missing);
    out.flag(gap.estimated);
    out.text(gap.cause);
  }
}

void SampleAssembler::restore(driftflow::StateReader& in) {
  if (in.value<std::uint64_t>() != config_.channels) {
    throw std::runtime_error("saved serial state has another number of channels");
  }
  values_ = in.values<double>();
  if (values_.size() % config_.channels != 0 ||
      values_.size() >= config_.batch_size * config_.channels) {
    throw std::runtime_error("saved serial state has a batch in progress of another shape");
  }
  next_index_ = in.value<std::uint64_t>();
  batch_first_index_ = in.value<std::uint64_t>();
  batch_first_ts_ = in.value<std::int64_t>();
  batch_first_rx_ = in.value<std::int64_t>();
  last_frame_rx_ = in.value<std::int64_t>();
  any_frame_ = in.flag("any_frame");
  anchor_index_ = in.value<std::uint64_t>();
  anchor_ns_ = in.value<std::int64_t>();
  const bool has_last = in.flag("has_counter");
  const auto last = in.value<std::uint64_t>();
  detector_.restore_last(has_last ? std::optional<std::uint64_t>(last) : std::nullopt);
  stats_.gaps = in.value<std::uint64_t>();
  stats_.missing_samples = in.value<std::uint64_t>();
  stats_.counter_discontinuities = in.value<std::uint64_t>();
  stats_.samples_out = in.value<std::uint64_t>();
  const auto recorded = in.value<std::uint64_t>();
  if (recorded > config_.max_recorded_gaps || recorded > in.remaining()) {
    throw std::runtime_error("saved serial state lists more gaps than it can hold");
  }
  stats_.recorded.clear();
  for (std::uint64_t k = 0; k < recorded; ++k) {
    Gap gap;
    gap.index = in.value<std::uint64_t>();
    gap.missing = in.value<std::uint64_t>();
    gap.estimated = in.flag("estimated");
    gap.cause = in.text();
    stats_.recorded.push_back(std::move(gap));
  }
  // The device went on sending while no one read it.
  reconnected_ = any_frame_;
  resumed_ = any_frame_;
}

void SerialCapture::save(driftflow::StateWriter& out) const {
  out.value(parser_->stats());
  out.value(reads_);
  out.value(reconnects_);
  out.value(disconnects_);
  assembler_.save(out);
}

void SerialCapture::restore(driftflow::StateReader& in) {
  parser_->restore_stats(in.value<ParseStats>());
  reads_ = in.value<std::uint64_t>();
  reconnects_ = in.value<std::uint64_t>();
  disconnects_ = in.value<std::uint64_t>();
  assembler_.restore(in);
}

}  // namespace serial
