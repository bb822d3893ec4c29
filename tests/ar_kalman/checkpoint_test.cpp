// Checkpoints of ar_kalman (filter_state.hpp): a filter restored from its
// snapshot, and the node's whole state saved into a StateBuffer and
// restored, go on bit for bit as the uninterrupted ones.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <driftflow/state_buffer.hpp>
#include <string>
#include <vector>

#include "filter_state.hpp"
#include "kalman_filter.hpp"

namespace {

using namespace ar_kalman;

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// An AR(1) drift plus white noise on `channels` interleaved channels, from a
// fixed linear congruential generator (the same on every platform).
std::vector<double> record(std::size_t n, unsigned channels) {
  std::uint64_t s = 12345;
  auto uniform = [&s] {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) * 0x1p-53 - 0.5;
  };
  std::vector<double> z(n * channels);
  for (unsigned c = 0; c < channels; ++c) {
    double x = 0;
    for (std::size_t i = 0; i < n; ++i) {
      x = 0.95 * x + 0.1 * uniform();
      z[i * channels + c] = x + 0.3 * uniform();
    }
  }
  return z;
}

// Uneven batch sizes: the steady AR(1) filter works in blocks of 8 samples
// within a call, so batch boundaries must match between the runs compared
// (they do in a graph: a resumed run gets the same batches).
std::vector<std::size_t> batch_sizes(std::size_t total) {
  const std::size_t pattern[] = {37, 64, 1, 100, 5, 8, 13, 90, 2, 256};
  std::vector<std::size_t> sizes;
  for (std::size_t at = 0, i = 0; at < total; ++i) {
    sizes.push_back(std::min(pattern[i % std::size(pattern)], total - at));
    at += sizes.back();
  }
  return sizes;
}

struct Output {
  std::vector<double> y, e;
};

// Filters batches [from, to) of `z` with one filter per channel; `change` is
// the batch at which a model of the same order with other variances comes
// (set_model), as a later ModelUpdate would.
void filter_batches(std::vector<std::unique_ptr<KalmanFilter>>& filters,
                    const std::vector<double>& z, unsigned channels,
                    const std::vector<std::size_t>& sizes, std::size_t from, std::size_t to,
                    std::size_t change, Output& out) {
  std::size_t at = 0;
  for (std::size_t b = 0; b < from; ++b) at += sizes[b];
  for (std::size_t b = from; b < to; ++b) {
    if (b == change) {
      for (auto& f : filters) {
        ArModel m = f->model();
        m.q *= 1.5;
        m.r *= 0.5;
        f->set_model(m);
      }
    }
    const std::size_t n = sizes[b];
    const std::span<const double> zb(z.data() + at * channels, n * channels);
    std::vector<double> y(n * channels), e(n * channels);
    for (unsigned c = 0; c < channels; ++c) filters[c]->run(zb, y, e, n, channels, c);
    out.y.insert(out.y.end(), y.begin(), y.end());
    out.e.insert(out.e.end(), e.begin(), e.end());
    at += n;
  }
}

std::vector<std::unique_ptr<KalmanFilter>> make_filters(const ArModel& m, const FilterOptions& o,
                                                        unsigned channels) {
  std::vector<std::unique_ptr<KalmanFilter>> filters;
  for (unsigned c = 0; c < channels; ++c) filters.push_back(make_filter(m, o));
  return filters;
}

struct FilterCase {
  std::vector<double> phi;
  double q, r;
};

const FilterCase kFilterCases[] = {
    {{}, 0.004, 0.09},                           // AR(0), white state
    {{0.95}, 0.0008, 0.0075},                    // AR(1): fixed size, scalar steady path
    {{1.2, -0.3}, 0.001, 0.01},                  // AR(2)
    {{0.5, 0.2, 0.1}, 0.001, 0.01},              // AR(3)
    {{0.4, 0.2, 0.1, 0.05, 0.02}, 0.001, 0.01},  // AR(5): the dynamic-size filter
};

TEST(ArKalmanCheckpoint, RestoredFilterGoesOnBitForBit) {
  const unsigned channels = 2;
  const auto z = record(1200, channels);
  const auto sizes = batch_sizes(1200);
  const std::size_t change = 6;  // a later model, before some cuts and after others
  for (const FilterCase& k : kFilterCases) {
    for (const auto covariance : {Covariance::kTextbook, Covariance::kPaper}) {
      for (const auto gain : {Gain::kAdaptive, Gain::kSteady}) {
        FilterOptions o;
        o.covariance = covariance;
        o.gain = gain;
        const ArModel m{k.phi, k.q, k.r};
        auto whole = make_filters(m, o, channels);
        Output want;
        filter_batches(whole, z, channels, sizes, 0, sizes.size(), change, want);
        for (std::size_t cut = 0; cut <= sizes.size(); cut += 3) {
          SCOPED_TRACE("AR(" + std::to_string(k.phi.size()) + "), " +
                       (covariance == Covariance::kPaper ? "paper" : "textbook") + ", " +
                       (gain == Gain::kSteady ? "steady" : "adaptive") + ", cut after batch " +
                       std::to_string(cut));
          auto before = make_filters(m, o, channels);
          Output got;
          filter_batches(before, z, channels, sizes, 0, cut, change, got);
          std::vector<std::unique_ptr<KalmanFilter>> after;
          for (const auto& f : before) {
            after.push_back(make_filter(f->model(), o));
            after.back()->restore(f->snapshot());
          }
          before.clear();
          filter_batches(after, z, channels, sizes, cut, sizes.size(), change, got);
          EXPECT_TRUE(same_bits(got.y, want.y));
          EXPECT_TRUE(same_bits(got.e, want.e));
          for (unsigned c = 0; c < channels; ++c) {
            EXPECT_TRUE(same_bits(after[c]->gain(), whole[c]->gain()));
            EXPECT_TRUE(same_bits(after[c]->prior_variance(), whole[c]->prior_variance()));
            EXPECT_TRUE(same_bits(after[c]->state(), whole[c]->state()));
          }
        }
      }
    }
  }
}

TEST(ArKalmanCheckpoint, SnapshotOfAnotherOrderIsRefused) {
  const FilterOptions o;
  const auto two = make_filter({{0.5, 0.2}, 0.001, 0.01}, o);
  const auto one = make_filter({{0.5}, 0.001, 0.01}, o);
  EXPECT_THROW(one->restore(two->snapshot()), std::invalid_argument);
}

// A node state with everything set: a model received, its reading, batches
// held, estimate autocovariances, running filters, sources and notes.
void fill(NodeState& s, driftflow::BatchPool& pool, const FilterOptions& o) {
  s.channels_ = 2;
  s.rate_ = 100.0;
  s.unit_ = "m/s^2";
  s.waiting_for_model_ = true;
  s.emit_innovation_ = true;
  s.input_ended_ = false;
  s.model_ended_ = true;
  s.said_buffering_ = true;
  driftflow::msg::ModelUpdate model;
  model.add_ar(0.95);
  model.add_ma(-0.3);
  model.set_innovation_variance(0.0123);
  model.set_process_variance(0.0008);
  model.set_measurement_variance(0.0075);
  model.set_mean(-9.80665);
  model.set_window_samples(4096);
  model.add_state_ar(0.951);
  s.model_ = model;
  s.reading_ = {{0.951}, 0.0008, 0.0075, "ARMA(1,1): AR part", "MA term left out"};
  s.models_received_ = 3;
  const auto z = record(300, 2);
  std::uint64_t index = 77;
  for (const std::size_t n : {100, 1, 49}) {
    driftflow::OutputBatch b = pool.allocate(n, 2);
    b.set_sample_rate_hz(100.0);
    b.set_unit("m/s^2");
    b.set_label("centered");
    b.set_first_index(index);
    b.set_first_timestamp_ns(static_cast<std::int64_t>(index) * 10'000'000 + 3);
    std::copy(z.begin() + static_cast<std::ptrdiff_t>(index - 77) * 2,
              z.begin() + static_cast<std::ptrdiff_t>(index - 77 + n) * 2, b.values().begin());
    s.pending_.push_back(b.release());
    s.pending_samples_ += n;
    index += n;
  }
  s.samples_in_ = 12345;
  s.autocov_ = {{0.1, 0.05, 0.02}, {0.2, 0.1, 0.04}};
  s.estimate_used_ = 150;
  s.filters_ = make_filters({{0.95}, 0.0008, 0.0075}, o, 2);
  const auto sizes = batch_sizes(300);
  Output ignored;
  filter_batches(s.filters_, z, 2, sizes, 0, sizes.size(), sizes.size(), ignored);
  s.source_ = {"model", "estimated", "previous model"};
  s.notes_ = {"channel 0: a note", "channel 1: another"};
}

TEST(ArKalmanCheckpoint, NodeStateRoundTripsThroughAStateBuffer) {
  for (const auto gain : {Gain::kAdaptive, Gain::kSteady}) {
    FilterOptions o;
    o.gain = gain;
    driftflow::BatchPool pool;
    NodeState saved_from;
    fill(saved_from, pool, o);
    driftflow::StateBuffer saved;
    save(saved_from, saved);

    NodeState restored;  // the fresh process: only the bytes carry over
    driftflow::StateBytesReader reader(saved.bytes());
    restore(restored, reader, o);
    driftflow::StateBuffer again;  // restoring loses nothing a second checkpoint needs
    save(restored, again);
    EXPECT_TRUE(again.bytes() == saved.bytes()) << "a second save differs from the first";

    EXPECT_EQ(restored.channels_, 2u);
    EXPECT_EQ(restored.rate_, 100.0);
    EXPECT_EQ(restored.unit_, "m/s^2");
    EXPECT_TRUE(restored.waiting_for_model_ && restored.emit_innovation_ &&
                !restored.input_ended_ && restored.model_ended_ && restored.said_buffering_);
    ASSERT_TRUE(restored.model_.has_value());
    EXPECT_EQ(restored.model_->SerializeAsString(), saved_from.model_->SerializeAsString());
    EXPECT_EQ(restored.reading_.phi, saved_from.reading_.phi);
    EXPECT_EQ(restored.reading_.form, saved_from.reading_.form);
    EXPECT_EQ(restored.reading_.note, saved_from.reading_.note);
    EXPECT_EQ(restored.models_received_, 3u);
    ASSERT_EQ(restored.pending_.size(), saved_from.pending_.size());
    for (std::size_t i = 0; i < restored.pending_.size(); ++i) {
      const driftflow::Batch& a = *restored.pending_[i];
      const driftflow::Batch& b = *saved_from.pending_[i];
      EXPECT_TRUE(same_bits({a.values().begin(), a.values().end()},
                            {b.values().begin(), b.values().end()}));
      EXPECT_EQ(a.channels(), b.channels());
      EXPECT_EQ(a.sample_rate_hz(), b.sample_rate_hz());
      EXPECT_EQ(a.unit(), b.unit());
      EXPECT_EQ(a.label(), b.label());
      EXPECT_EQ(a.first_index(), b.first_index());
      EXPECT_EQ(a.first_timestamp_ns(), b.first_timestamp_ns());
    }
    EXPECT_EQ(restored.pending_samples_, 150u);
    EXPECT_EQ(restored.samples_in_, 12345u);
    EXPECT_EQ(restored.autocov_, saved_from.autocov_);
    EXPECT_EQ(restored.estimate_used_, 150u);
    EXPECT_EQ(restored.source_, saved_from.source_);
    EXPECT_EQ(restored.notes_, saved_from.notes_);

    // The filters go on as the saved ones.
    const auto z = record(500, 2);
    const auto sizes = batch_sizes(500);
    Output want, got;
    filter_batches(saved_from.filters_, z, 2, sizes, 0, sizes.size(), sizes.size(), want);
    filter_batches(restored.filters_, z, 2, sizes, 0, sizes.size(), sizes.size(), got);
    EXPECT_TRUE(same_bits(got.y, want.y));
    EXPECT_TRUE(same_bits(got.e, want.e));
    restored.pending_.clear();
  }
}

TEST(ArKalmanCheckpoint, FreshStateRoundTrips) {
  NodeState fresh;
  driftflow::StateBuffer saved;
  save(fresh, saved);
  NodeState restored;
  driftflow::StateBytesReader reader(saved.bytes());
  restore(restored, reader, FilterOptions{});
  EXPECT_FALSE(restored.model_.has_value());
  EXPECT_TRUE(restored.pending_.empty());
  EXPECT_TRUE(restored.filters_.empty());
  EXPECT_EQ(restored.source_, fresh.source_);
}

TEST(ArKalmanCheckpoint, DamagedStateIsRefused) {
  const FilterOptions o;
  driftflow::BatchPool pool;
  NodeState s;
  fill(s, pool, o);
  driftflow::StateBuffer saved;
  save(s, saved);
  std::vector<std::byte> bytes = saved.bytes();

  const std::vector<std::byte> cut(bytes.begin(), bytes.end() - 5);
  NodeState short_state;
  driftflow::StateBytesReader short_reader(cut);
  EXPECT_THROW(restore(short_state, short_reader, o), std::runtime_error);

  bytes.push_back(std::byte{0});
  NodeState long_state;
  driftflow::StateBytesReader long_reader(bytes);
  EXPECT_THROW(restore(long_state, long_reader, o), std::runtime_error);
}

}  // namespace
