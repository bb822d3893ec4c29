#include "identifier_state.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace model_identifier {

BatchCopy HeldBatch::copy() const {
  if (!received_) return saved_;
  const driftflow::Batch& b = *received_;
  const auto v = b.values();
  return {b.channels(),
          b.sample_rate_hz(),
          b.unit(),
          b.label(),
          b.first_index(),
          b.first_timestamp_ns(),
          std::vector<double>(v.begin(), v.end())};
}

void IdentifierState::append(const driftflow::Batch& batch) {
  if (samples_seen_ == 0) {
    first_index_ = batch.first_index();
    unit_ = batch.unit();
  }
  const std::uint32_t channels = batch.channels();
  const auto v = batch.values();
  const std::size_t samples = batch.samples();
  // Samples before dropped_ (between two sliding windows a hop longer than
  // the window apart) are in no window.
  const std::size_t skip =
      dropped_ > samples_seen_ ? std::min(dropped_ - samples_seen_, samples) : std::size_t{0};
  for (std::size_t i = skip; i < samples; ++i) series_.push_back(v[i * channels + channel_]);
  samples_seen_ += samples;
  held_.emplace_back(batch);
}

std::optional<std::size_t> IdentifierState::next_window() const {
  if (plan_.window == 0) return std::nullopt;
  const std::size_t end =
      plan_.sliding ? plan_.window + windows_done_ * plan_.hop : plan_.window * (windows_done_ + 1);
  if (end > samples_seen_) return std::nullopt;
  return end - plan_.window;
}

std::span<const double> IdentifierState::values(std::size_t begin, std::size_t count) const {
  if (begin < dropped_ || begin + count > dropped_ + series_.size()) {
    throw std::logic_error("model_identifier: samples " + std::to_string(begin) + " + " +
                           std::to_string(count) + " are not held (from " +
                           std::to_string(dropped_) + ", " + std::to_string(series_.size()) +
                           " held)");
  }
  return {series_.data() + (begin - dropped_), count};
}

void IdentifierState::window_done(std::size_t begin) {
  released_ = begin + plan_.window;
  ++windows_done_;
  // Sliding and tumbling windows never look back before the next start.
  const std::size_t keep_from = plan_.sliding ? begin + plan_.hop : begin + plan_.window;
  if (keep_from > dropped_) {
    // A hop longer than the window starts the next one after the samples
    // that have arrived: drop them all, and append() skips the rest.
    const std::size_t drop = std::min(keep_from - dropped_, series_.size());
    series_.erase(series_.begin(), series_.begin() + static_cast<std::ptrdiff_t>(drop));
    dropped_ = keep_from;
  }
}

void IdentifierState::pop_released(const std::function<void(const HeldBatch&)>& send) {
  while (!held_.empty()) {
    const HeldBatch& b = held_.front();
    const std::size_t end = forwarded_ + b.samples();
    if (end > released_) break;
    send(b);
    forwarded_ = end;
    held_.pop_front();
  }
}

namespace {

void write_batch(driftflow::StateWriter& out, const HeldBatch& held) {
  const driftflow::Batch* b = held.received();
  const BatchCopy& s = held.saved();
  out.value<std::uint32_t>(held.channels());
  out.value<double>(b ? b->sample_rate_hz() : s.sample_rate_hz);
  out.text(b ? b->unit() : s.unit);
  out.text(b ? b->label() : s.label);
  out.value<std::uint64_t>(b ? b->first_index() : s.first_index);
  out.value<std::int64_t>(b ? b->first_timestamp_ns() : s.first_timestamp_ns);
  out.values(held.values());
}

BatchCopy read_batch(driftflow::StateReader& in) {
  BatchCopy c;
  c.channels = in.value<std::uint32_t>();
  c.sample_rate_hz = in.value<double>();
  c.unit = in.text();
  c.label = in.text();
  c.first_index = in.value<std::uint64_t>();
  c.first_timestamp_ns = in.value<std::int64_t>();
  c.values = in.values<double>();
  if (c.channels == 0 || c.values.size() % c.channels != 0) {
    throw std::runtime_error("saved state has a held batch of " + std::to_string(c.values.size()) +
                             " values in " + std::to_string(c.channels) + " channels");
  }
  return c;
}

}  // namespace

// The counters, the held batches (values as raw doubles, with everything a
// batch emitted in their place must carry), the channel values before the
// first held sample (a sliding window's overlap already forwarded; the
// rest are in the held batches), each result as CBOR (which keeps every
// number's type and bits, so identify.json prints the same) and the notes.
void IdentifierState::save(driftflow::StateWriter& out) const {
  for (std::size_t n : {samples_seen_, released_, forwarded_, windows_done_, dropped_}) {
    out.value<std::uint64_t>(n);
  }
  out.value<std::uint64_t>(first_index_);
  out.text(unit_);
  out.value<std::uint64_t>(held_.size());
  for (const auto& held : held_) write_batch(out, held);
  const std::size_t before_held = forwarded_ > dropped_ ? forwarded_ - dropped_ : 0;
  out.values(std::span<const double>(series_.data(), before_held));
  out.value<std::uint64_t>(series_.size());
  out.value<std::uint64_t>(results_.size());
  for (const auto& result : results_) out.values(nlohmann::json::to_cbor(result));
  out.value<std::uint64_t>(abandoned_.size());
  for (const auto& why : abandoned_) out.text(why);
}

void IdentifierState::restore(driftflow::StateReader& in) {
  if (samples_seen_ != 0 || !held_.empty()) {
    throw std::logic_error("model_identifier: restore into a state that has taken batches");
  }
  auto count = [&in] { return static_cast<std::size_t>(in.value<std::uint64_t>()); };
  samples_seen_ = count();
  released_ = count();
  forwarded_ = count();
  windows_done_ = count();
  dropped_ = count();
  first_index_ = in.value<std::uint64_t>();
  unit_ = in.text();
  if (!(forwarded_ <= released_ && released_ <= samples_seen_)) {
    throw std::runtime_error("saved state forwards past what it released or has seen");
  }
  auto items = [&in](std::size_t min_bytes, const char* what) {
    return static_cast<std::size_t>(in.count(min_bytes, what));
  };
  std::size_t held_samples = 0;
  // A held batch: its channels (4 bytes), then rate, two text lengths,
  // index, time and value count (8 bytes each).
  for (std::size_t n = items(4 + 6 * 8, "held batches"); n > 0; --n) {
    BatchCopy c = read_batch(in);
    if (c.channels <= channel_) {
      throw std::runtime_error("saved state has a held batch of " + std::to_string(c.channels) +
                               " channel(s), without channel " + std::to_string(channel_));
    }
    held_samples += c.samples();
    held_.emplace_back(std::move(c));
  }
  if (held_samples != samples_seen_ - forwarded_) {
    throw std::runtime_error("saved state holds " + std::to_string(held_samples) +
                             " samples, its counters " +
                             std::to_string(samples_seen_ - forwarded_));
  }
  series_ = in.values<double>();
  if (series_.size() != (forwarded_ > dropped_ ? forwarded_ - dropped_ : 0)) {
    throw std::runtime_error("saved state has channel values that do not fit its counters");
  }
  // The rest, from the held batches: the samples from dropped_ on.
  std::size_t at = forwarded_;
  for (const auto& held : held_) {
    const auto v = held.values();
    const std::uint32_t channels = held.channels();
    for (std::size_t i = 0; i < held.samples(); ++i, ++at) {
      if (at >= dropped_) series_.push_back(v[i * channels + channel_]);
    }
  }
  if (series_.size() != count()) {
    throw std::runtime_error("saved state's channel values do not add up to what it held");
  }
  for (std::size_t n = items(sizeof(std::uint64_t), "window results"); n > 0; --n) {
    const auto cbor = in.values<std::uint8_t>();
    try {
      results_.push_back(nlohmann::json::from_cbor(cbor));
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error("saved state has a damaged window result: " + std::string(e.what()));
    }
  }
  for (std::size_t n = items(sizeof(std::uint64_t), "notes"); n > 0; --n) {
    abandoned_.push_back(in.text());
  }
  if (in.remaining() != 0) {
    throw std::runtime_error("saved state has " + std::to_string(in.remaining()) +
                             " bytes more than model_identifier wrote");
  }
}

}  // namespace model_identifier
