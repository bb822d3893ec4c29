#include "paired_streams.hpp"

#include <algorithm>

namespace combine {

namespace {
std::string num(double v) {
  std::string s = std::to_string(v);
  s.erase(s.find_last_not_of('0') + 1);
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}
}  // namespace

PairedStreams::PairedStreams(Mode mode, std::string name_a, std::string name_b) : mode_(mode) {
  names_[0] = std::move(name_a);
  names_[1] = std::move(name_b);
}

void PairedStreams::push(int side, std::uint64_t first_index, double sample_rate_hz,
                         unsigned channels, std::span<const double> values) {
  const int other = 1 - side;
  const std::string& me = names_[side];
  const std::string& them = names_[other];
  if (values.size() % channels != 0) {
    throw AlignmentError("input '" + me + "': " + std::to_string(values.size()) +
                         " values are not a whole number of " + std::to_string(channels) +
                         "-channel samples");
  }
  if (ended_[side]) throw AlignmentError("input '" + me + "' sent samples after its end");
  if (rate_ && *rate_ != sample_rate_hz) {
    throw AlignmentError("streams are not sample-aligned: '" + me + "' is at " +
                         num(sample_rate_hz) + " Hz, '" + them + "' at " + num(*rate_) + " Hz");
  }
  if (channels_ && *channels_ != channels) {
    throw AlignmentError("streams are not sample-aligned: '" + me + "' has " +
                         std::to_string(channels) + " channels, '" + them + "' " +
                         std::to_string(*channels_));
  }
  rate_ = sample_rate_hz;
  channels_ = channels;
  if (!first_[side]) {
    if (first_[other] && *first_[other] != first_index) {
      throw AlignmentError("streams are not sample-aligned: '" + me + "' starts at sample " +
                           std::to_string(first_index) + ", '" + them + "' at sample " +
                           std::to_string(*first_[other]));
    }
    first_[side] = first_index;
    if (!first_[other]) next_out_ = first_index;
  }
  const std::uint64_t expected = *first_[side] + received_[side];
  if (first_index != expected) {
    throw AlignmentError("input '" + me + "' is not contiguous: expected sample " +
                         std::to_string(expected) + ", got " + std::to_string(first_index));
  }
  received_[side] += values.size() / channels;
  pending_[side].insert(pending_[side].end(), values.begin(), values.end());
  check_lengths();
}

std::uint64_t PairedStreams::take(std::vector<double>& out) {
  out.clear();
  const std::uint64_t first = next_out_;
  const std::size_t n = std::min(pending_[0].size(), pending_[1].size());
  out.resize(n);
  const double sign = mode_ == Mode::kSum ? 1.0 : -1.0;
  for (std::size_t i = 0; i < n; ++i) out[i] = pending_[0][i] + sign * pending_[1][i];
  pending_[0].erase(pending_[0].begin(), pending_[0].begin() + static_cast<std::ptrdiff_t>(n));
  pending_[1].erase(pending_[1].begin(), pending_[1].begin() + static_cast<std::ptrdiff_t>(n));
  next_out_ += n / (channels_ ? *channels_ : 1u);
  return first;
}

void PairedStreams::end(int side) {
  ended_[side] = true;
  check_lengths();
}

void PairedStreams::check_lengths() const {
  for (int side = 0; side < 2; ++side) {
    const int other = 1 - side;
    const bool too_long = ended_[side] && received_[other] > received_[side];
    const bool both_ended_differ = ended_[0] && ended_[1] && received_[0] != received_[1];
    if (too_long || both_ended_differ) {
      throw AlignmentError("streams are not sample-aligned: '" + names_[0] + "' has " +
                           std::to_string(received_[0]) + " samples" +
                           (ended_[0] ? "" : " so far") + ", '" + names_[1] + "' has " +
                           std::to_string(received_[1]) + (ended_[1] ? "" : " so far"));
    }
  }
}

}  // namespace combine
