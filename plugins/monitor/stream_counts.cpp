#include <algorithm>
#include <chrono>
#include <cmath>

#include "stream_figures.hpp"

namespace monitor {
namespace {

constexpr std::size_t kLatencyBatches = 2000;
constexpr double kDayUs = 86400e6;
constexpr std::int64_t kArrivalSpacingNs = 10'000'000;

double percentile(const std::vector<double>& sorted, double q) {
  const double rank = q / 100.0 * static_cast<double>(sorted.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(rank));
  const std::size_t above = std::min(below + 1, sorted.size() - 1);
  return sorted[below] + (sorted[above] - sorted[below]) * (rank - static_cast<double>(below));
}

}  // namespace

std::int64_t monotonic_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::uint64_t window_samples(const StreamSettings& settings, double sample_rate_hz) {
  const double samples = sample_rate_hz > 0 ? settings.window_s * sample_rate_hz : 1000.0;
  return std::max<std::uint64_t>(1, static_cast<std::uint64_t>(samples));
}

void StreamCounts::add(const BatchView& batch, std::int64_t arrival_ns) {
  const std::size_t n = batch.samples();
  if (!started_) {
    started_ = true;
    channels_ = batch.channels;
    nominal_rate_hz_ = batch.sample_rate_hz;
    if (batch.unit) unit_ = *batch.unit;
    if (batch.label) label_ = *batch.label;
    next_index_ = batch.first_index;
  }
  ++batches_;
  if (batch.first_index > next_index_) {
    ++gaps_;
    missing_ += batch.first_index - next_index_;
    gap_ranges_.push_back({next_index_, batch.first_index - 1});
    if (gap_ranges_.size() > settings_.max_gap_ranges) gap_ranges_.pop_front();
  } else if (batch.first_index < next_index_) {
    // A repeat, or a sender that started its count again: the stream goes
    // on from here, so later gaps are still found.
    ++repeats_;
  }
  next_index_ = batch.first_index + n;
  samples_ += n;
  last_arrival_ns_ = arrival_ns;
  // One arrival per 10 ms (or per window / 1000) is enough for a rate over
  // seconds, and keeps the record small however many batches arrive.
  const auto spacing = std::max(
      kArrivalSpacingNs, static_cast<std::int64_t>(settings_.window_s * 1e6));  // <= 1000 kept
  if (arrivals_.empty() || arrival_ns - arrivals_.back().first >= spacing) {
    arrivals_.emplace_back(arrival_ns, samples_);
  }
  const auto horizon = static_cast<std::int64_t>(settings_.window_s * 1e9);
  while (arrivals_.size() > 2 && arrival_ns - arrivals_.front().first > horizon) {
    arrivals_.pop_front();
  }
  if (settings_.network && n > 0) track_latency(batch, arrival_ns);
}

void StreamCounts::track_latency(const BatchView& batch, std::int64_t arrival_ns) {
  const std::size_t n = batch.samples();
  double last_ns = static_cast<double>(batch.first_timestamp_ns);
  if (n > 1 && batch.sample_rate_hz > 0) {
    last_ns += static_cast<double>(n - 1) / batch.sample_rate_hz * 1e9;
  }
  const double latency_us = (static_cast<double>(arrival_ns) - last_ns) * 1e-3;
  if (!(latency_us >= 0 && latency_us < kDayUs)) {  // another clock: not a latency
    ++latency_rejected_;
    return;
  }
  if (latency_us_.size() < kLatencyBatches) {
    latency_us_.push_back(latency_us);
  } else {
    latency_us_[latency_next_] = latency_us;
  }
  latency_next_ = (latency_next_ + 1) % kLatencyBatches;
}

void StreamCounts::describe(nlohmann::json& j, std::int64_t now_ns) const {
  using nlohmann::json;
  j["name"] = settings_.name;
  j["started"] = started_;
  j["ended"] = ended_;
  j["unit"] = unit_;
  j["label"] = label_;
  j["channels"] = channels_;
  j["samples"] = samples_;
  j["batches"] = batches_;
  j["nominal_rate_hz"] = nominal_rate_hz_;
  j["network"] = settings_.network;
  j["measured_rate_hz"] = nullptr;
  if (!arrivals_.empty()) {
    // Samples that came after the oldest arrival kept, over the time since
    // then: up to now while the stream runs, so a stream that falls silent
    // shows its rate falling; up to its last batch once it has ended.
    const std::int64_t until = ended_ ? last_arrival_ns_ : std::max(now_ns, last_arrival_ns_);
    const auto horizon = static_cast<std::int64_t>(settings_.window_s * 1e9);
    if (!ended_ && until - last_arrival_ns_ > horizon) {
      j["measured_rate_hz"] = 0.0;  // nothing in the whole window
    } else {
      auto from = arrivals_.begin();
      while (std::next(from) != arrivals_.end() && until - from->first > horizon) ++from;
      const double seconds = static_cast<double>(until - from->first) * 1e-9;
      if (seconds > 0)
        j["measured_rate_hz"] = static_cast<double>(samples_ - from->second) / seconds;
    }
  }
  j["since_last_batch_s"] =
      batches_ == 0 ? json(nullptr) : json(static_cast<double>(now_ns - last_arrival_ns_) * 1e-9);
  json ranges = json::array();
  for (const auto& g : gap_ranges_) ranges.push_back({g.first, g.last});
  j["gaps"] = {{"count", gaps_}, {"missing", missing_}, {"repeats", repeats_}, {"recent", ranges}};
  j["latency_us"] = nullptr;
  if (!latency_us_.empty()) {
    std::vector<double> sorted = latency_us_;
    std::sort(sorted.begin(), sorted.end());
    j["latency_us"] = {{"batches", sorted.size()},      {"p50", percentile(sorted, 50)},
                       {"p90", percentile(sorted, 90)}, {"p99", percentile(sorted, 99)},
                       {"max", sorted.back()},          {"rejected", latency_rejected_}};
  }
}

}  // namespace monitor
