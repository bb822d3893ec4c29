// Checkpoints of the centering node's state (checkpoint.hpp): saved after k
// batches into a StateBuffer, restored into a fresh state, the rest of the
// input gives the uninterrupted run's batches and report, bit for bit.
#include "checkpoint.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <driftflow/state_buffer.hpp>
#include <string>
#include <vector>

#include "centering.hpp"

namespace {

using centering::Config;
using centering::Mode;
using centering::NodeState;
using driftflow::BatchPtr;

// A batch as the node emits it: values and every field of its metadata.
struct Emitted {
  std::vector<double> values;
  std::uint32_t channels = 0;
  double rate = 0;
  std::string unit, label;
  std::uint64_t first_index = 0;
  std::int64_t first_timestamp_ns = 0;
};

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

// The plugin's on_batch / on_input_end over a NodeState (plugin.cpp, without
// the engine): held batches wait for the mean, then go out centered.
struct Driver {
  explicit Driver(Config c) : config(std::move(c)) {}

  void on_batch(const BatchPtr& b) {
    if (!state.center_) {
      state.channels_ = b->channels();
      state.rate_ = b->sample_rate_hz();
      state.unit_ = b->unit();
      Config c = config;
      c.channels = b->channels();
      c.sample_rate_hz = b->sample_rate_hz();
      state.center_.emplace(c);
    }
    if (state.center_->ready()) {
      emit(*b);
      return;
    }
    state.center_->observe(b->values());
    state.pending_.push_back(b);
    if (state.center_->ready()) flush();
  }
  void end() {
    if (state.center_ && !state.center_->ready()) {
      state.center_->finalize();
      flush();
    }
  }
  void flush() {
    for (const BatchPtr& b : state.pending_) emit(*b);
    state.pending_.clear();
    state.restored_pool_.reset();
  }
  void emit(const driftflow::Batch& b) {
    Emitted e{{b.values().begin(), b.values().end()},
              b.channels(),
              b.sample_rate_hz(),
              b.unit(),
              b.label(),
              b.first_index(),
              b.first_timestamp_ns()};
    state.center_->apply(e.values);
    out.push_back(std::move(e));
  }

  Config config;
  NodeState state;
  std::vector<Emitted> out;
};

// Batches of uneven sizes with the metadata the node must keep.
std::vector<BatchPtr> stream(driftflow::BatchPool& pool, unsigned channels, double scale) {
  const std::size_t sizes[] = {37, 64, 1, 100, 5, 64, 64, 13, 90, 2};
  std::vector<BatchPtr> batches;
  std::uint64_t index = 1000;
  for (const std::size_t n : sizes) {
    driftflow::OutputBatch b = pool.allocate(n, channels);
    b.set_sample_rate_hz(250.0);
    b.set_unit("m/s^2");
    b.set_label("raw");
    b.set_first_index(index);
    b.set_first_timestamp_ns(1'700'000'000'000'000'000 +
                             static_cast<std::int64_t>(index) * 4'000'000);
    for (std::size_t i = 0; i < n; ++i) {
      for (unsigned c = 0; c < channels; ++c) {
        const double k = static_cast<double>(index + i);
        b.values()[i * channels + c] =
            scale * (-9.80665 + 0.5 * c + 0.01 * std::sin(0.37 * k + c) + 1e-4 * std::fmod(k, 7));
      }
    }
    index += n;
    batches.push_back(b.release());
  }
  return batches;
}

void expect_same(const std::vector<Emitted>& got, const std::vector<Emitted>& want) {
  ASSERT_EQ(got.size(), want.size()) << "batch boundaries differ";
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_TRUE(same_bits(got[i].values, want[i].values)) << "batch " << i;
    EXPECT_EQ(got[i].channels, want[i].channels) << i;
    EXPECT_EQ(std::memcmp(&got[i].rate, &want[i].rate, sizeof(double)), 0) << i;
    EXPECT_EQ(got[i].unit, want[i].unit) << i;
    EXPECT_EQ(got[i].label, want[i].label) << i;
    EXPECT_EQ(got[i].first_index, want[i].first_index) << i;
    EXPECT_EQ(got[i].first_timestamp_ns, want[i].first_timestamp_ns) << i;
  }
}

void expect_same(const centering::Report& got, const centering::Report& want) {
  EXPECT_EQ(got.samples, want.samples);
  EXPECT_EQ(got.samples_in_mean, want.samples_in_mean);
  EXPECT_TRUE(same_bits(got.mean, want.mean));
  EXPECT_TRUE(same_bits(got.average_removed, want.average_removed));
}

struct Case {
  const char* name;
  Config config;
  double scale = 1.0;
};

std::vector<Case> cases() {
  std::vector<Case> all;
  Config c;
  c.mode = Mode::kAll;
  all.push_back({"all", c});
  all.push_back({"all, sums scaled against overflow", c, 1e304});
  c = {};
  c.mode = Mode::kFirst;
  c.first_samples = 150;  // reached inside the fourth batch
  all.push_back({"first", c});
  c.first_samples = 100000;  // never reached: the mean of what arrived
  all.push_back({"first, short stream", c});
  c = {};
  c.mode = Mode::kRunningCumulative;
  all.push_back({"running cumulative", c});
  c = {};
  c.mode = Mode::kRunningExponential;
  c.time_constant_s = 0.1;
  all.push_back({"running exponential", c});
  c = {};
  c.mode = Mode::kFixed;
  c.fixed_values = {-9.8};
  all.push_back({"fixed", c});
  return all;
}

TEST(CenteringCheckpoint, RestoredRunEqualsTheUninterruptedOneBitForBit) {
  for (const unsigned channels : {1u, 3u}) {
    for (const Case& k : cases()) {
      driftflow::BatchPool pool;
      const auto batches = stream(pool, channels, k.scale);
      Driver whole(k.config);
      for (const auto& b : batches) whole.on_batch(b);
      whole.end();
      for (std::size_t cut = 0; cut <= batches.size(); ++cut) {
        SCOPED_TRACE(std::string(k.name) + ", " + std::to_string(channels) +
                     " channels, checkpoint after " + std::to_string(cut) + " batches");
        Driver before(k.config);
        for (std::size_t i = 0; i < cut; ++i) before.on_batch(batches[i]);
        driftflow::StateBuffer saved;
        centering::save(before.state, saved);

        Driver after(k.config);  // the fresh process: only the bytes carry over
        driftflow::StateBytesReader reader(saved.bytes());
        centering::restore(after.state, reader);
        driftflow::StateBuffer again;  // restoring loses nothing a second checkpoint needs
        centering::save(after.state, again);
        EXPECT_TRUE(again.bytes() == saved.bytes()) << "a second save differs from the first";

        after.out = before.out;  // what the first process had emitted
        for (std::size_t i = cut; i < batches.size(); ++i) after.on_batch(batches[i]);
        after.end();
        expect_same(after.out, whole.out);
        ASSERT_EQ(after.state.center_.has_value(), whole.state.center_.has_value());
        expect_same(after.state.center_->report(), whole.state.center_->report());
        EXPECT_EQ(after.state.channels_, whole.state.channels_);
        EXPECT_EQ(after.state.rate_, whole.state.rate_);
        EXPECT_EQ(after.state.unit_, whole.state.unit_);
      }
    }
  }
}

TEST(CenteringCheckpoint, DamagedStateIsRefused) {
  driftflow::BatchPool pool;
  Config c;
  c.mode = Mode::kAll;
  Driver d(c);
  for (const auto& b : stream(pool, 2, 1.0)) d.on_batch(b);
  driftflow::StateBuffer saved;
  centering::save(d.state, saved);
  std::vector<std::byte> bytes = saved.bytes();

  const std::vector<std::byte> cut(bytes.begin(), bytes.end() - 9);
  NodeState short_state;
  driftflow::StateBytesReader short_reader(cut);
  EXPECT_THROW(centering::restore(short_state, short_reader), std::runtime_error);

  bytes.push_back(std::byte{0});
  NodeState long_state;
  driftflow::StateBytesReader long_reader(bytes);
  EXPECT_THROW(centering::restore(long_state, long_reader), std::runtime_error);
}

TEST(CenteringCheckpoint, SnapshotOfAnotherChannelCountIsRefused) {
  Config c;
  c.mode = Mode::kAll;
  c.channels = 2;
  centering::Centering two(c);
  c.channels = 3;
  centering::Centering three(c);
  EXPECT_THROW(three.restore(two.snapshot()), std::invalid_argument);
}

}  // namespace
