#include <algorithm>
#include <limits>

#include "stream_figures.hpp"

namespace monitor {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

void StreamAnalysis::start(const BatchView& batch) {
  started_ = true;
  channels_ = batch.channels;
  rate_hz_ = batch.sample_rate_hz;
  window_ = window_samples(settings_, rate_hz_);
  drawn_ = std::min<std::size_t>(channels_, settings_.plot_channels);
  // Rounded up, so plot_points points cover at least the window.
  bucket_size_ =
      std::max<std::uint64_t>(1, (window_ + settings_.plot_points - 1) / settings_.plot_points);
  point_index_.assign(settings_.plot_points, 0);
  point_min_.assign(settings_.plot_points * drawn_, kInf);
  point_max_.assign(settings_.plot_points * drawn_, -kInf);
  rails_.assign(channels_, Rail{});
  for (std::uint32_t c = 0; c < channels_; ++c) {
    rails_[c].all_min = rails_[c].all_max = rails_[c].run_value = batch.values[c];
  }
}

void StreamAnalysis::add(const BatchView& batch) {
  if (batch.samples() == 0) return;
  if (!started_) start(batch);
  if (batch.channels != channels_) return;  // the engine refuses this; never mix shapes here
  if (analysed_ > 0 && batch.first_index != next_index_) {
    allan_.break_continuity();
    for (Rail& r : rails_) r.run_length = 0;
  }
  next_index_ = batch.first_index + batch.samples();
  analysed_ += batch.samples();
  add_to_window(batch);
  add_to_trace(batch);
  track_rails(batch);
  for (std::size_t i = 0; i < batch.samples(); ++i) allan_.add(batch.values[i * channels_]);
}

void StreamAnalysis::add_to_window(const BatchView& batch) {
  // The window is made of slices of about 1/50 of it: small batches share
  // one, a large batch is cut into several, so the window holds between
  // one window and one window plus a slice whatever the batch size.
  const std::uint64_t slice = std::max<std::uint64_t>(1, window_ / 50);
  const std::size_t n = batch.samples();
  std::size_t i = 0;
  while (i < n) {
    if (slices_.empty() || slices_.back().samples >= slice) {
      Summary s;
      s.min.assign(channels_, kInf);
      s.max.assign(channels_, -kInf);
      s.sum.assign(channels_, 0.0);
      slices_.push_back(std::move(s));
    }
    Summary& s = slices_.back();
    const std::size_t take = std::min<std::size_t>(n - i, slice - s.samples);
    for (std::size_t k = i; k < i + take; ++k) {
      for (std::uint32_t c = 0; c < channels_; ++c) {
        const double v = batch.values[k * channels_ + c];
        s.min[c] = std::min(s.min[c], v);
        s.max[c] = std::max(s.max[c], v);
        s.sum[c] += v;
      }
    }
    s.samples += take;
    slices_held_ += take;
    i += take;
    while (slices_.size() > 1 && slices_held_ - slices_.front().samples >= window_) {
      slices_held_ -= slices_.front().samples;
      slices_.pop_front();
    }
  }
}

void StreamAnalysis::add_to_trace(const BatchView& batch) {
  const std::size_t n = batch.samples();
  const std::size_t ring = settings_.plot_points;
  for (std::size_t i = 0; i < n; ++i) {
    if (bucket_filled_ == 0) {  // a new point, replacing the oldest when the ring is full
      newest_ = points_ == 0 ? 0 : (newest_ + 1) % ring;
      points_ = std::min(points_ + 1, ring);
      point_index_[newest_] = batch.first_index + i;
      std::fill_n(point_min_.begin() + static_cast<std::ptrdiff_t>(newest_ * drawn_), drawn_, kInf);
      std::fill_n(point_max_.begin() + static_cast<std::ptrdiff_t>(newest_ * drawn_), drawn_,
                  -kInf);
    }
    double* lo = point_min_.data() + newest_ * drawn_;
    double* hi = point_max_.data() + newest_ * drawn_;
    for (std::size_t c = 0; c < drawn_; ++c) {
      const double v = batch.values[i * channels_ + c];
      lo[c] = std::min(lo[c], v);
      hi[c] = std::max(hi[c], v);
    }
    if (++bucket_filled_ == bucket_size_) bucket_filled_ = 0;
  }
}

void StreamAnalysis::track_rails(const BatchView& batch) {
  const std::size_t n = batch.samples();
  for (std::uint32_t c = 0; c < channels_; ++c) {
    Rail& r = rails_[c];
    for (std::size_t i = 0; i < n; ++i) {
      const double v = batch.values[i * channels_ + c];
      r.all_min = std::min(r.all_min, v);
      r.all_max = std::max(r.all_max, v);
      if (v == r.run_value) {
        ++r.run_length;
      } else {
        r.run_value = v;
        r.run_length = 1;
      }
      // A run counts once it reaches saturation_run samples at the extreme
      // seen so far: a converter clipping at full scale repeats its rail.
      if (r.run_length >= settings_.saturation_run && (v == r.all_min || v == r.all_max)) {
        r.stuck_samples += r.run_length == settings_.saturation_run ? r.run_length : 1;
        r.longest = std::max(r.longest, r.run_length);
        r.stuck_value = v;
      }
    }
  }
}

void StreamAnalysis::describe(nlohmann::json& j) const {
  using nlohmann::json;
  j["analysed_samples"] = analysed_;

  json window = json::array();
  for (std::uint32_t c = 0; c < channels_ && !slices_.empty(); ++c) {
    double lo = kInf, hi = -kInf, sum = 0;
    for (const auto& s : slices_) {
      lo = std::min(lo, s.min[c]);
      hi = std::max(hi, s.max[c]);
      sum += s.sum[c];
    }
    window.push_back({{"min", lo}, {"max", hi}, {"mean", sum / static_cast<double>(slices_held_)}});
  }
  j["window"] = {{"samples", slices_held_}, {"seconds", settings_.window_s}, {"channels", window}};

  json saturation = json::array();
  for (std::uint32_t c = 0; c < rails_.size(); ++c) {
    const Rail& r = rails_[c];
    if (r.stuck_samples == 0) continue;
    const bool now_stuck = r.run_length >= settings_.saturation_run &&
                           (r.run_value == r.all_min || r.run_value == r.all_max);
    saturation.push_back({{"channel", c},
                          {"value", r.stuck_value},
                          {"stuck_samples", r.stuck_samples},
                          {"longest_run", r.longest},
                          {"stuck_now", now_stuck}});
  }
  j["saturation"] = saturation;

  json index = json::array();
  json channels = json::array();
  for (std::size_t c = 0; c < drawn_; ++c)
    channels.push_back({{"min", json::array()}, {"max", json::array()}});
  const std::size_t ring = settings_.plot_points;
  for (std::size_t k = 0; k < points_; ++k) {  // oldest first
    const std::size_t at = (newest_ + ring + 1 - points_ + k) % ring;
    index.push_back(point_index_[at]);
    for (std::size_t c = 0; c < drawn_; ++c) {
      channels[c]["min"].push_back(point_min_[at * drawn_ + c]);
      channels[c]["max"].push_back(point_max_[at * drawn_ + c]);
    }
  }
  j["trace"] = {{"bucket_samples", bucket_size_}, {"index", index}, {"channels", channels}};

  json tau = json::array(), adev = json::array();
  for (const auto& p : allan_.curve(3)) {
    tau.push_back(rate_hz_ > 0 ? static_cast<double>(p.block_samples) / rate_hz_
                               : static_cast<double>(p.block_samples));
    adev.push_back(p.adev);
  }
  j["allan"] = {{"tau", tau},
                {"adev", adev},
                {"tau_unit", rate_hz_ > 0 ? "s" : "samples"},
                {"estimator", "non-overlapping, octave tau, channel 0"}};
}

}  // namespace monitor
