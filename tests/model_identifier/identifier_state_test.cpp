// model_identifier's checkpoint state: saved part-way through a stream,
// restored into a fresh state and fed the rest, it identifies the same
// windows of the same values, releases the same batches (values, metadata,
// boundaries) in the same order, and keeps the same results for
// identify.json, bit for bit, as a state that never stopped; in every
// window mode, at every batch boundary. The windows' "identification" here
// is a stand-in that records what it was given; the node drives the state
// the same way (plugin.cpp).
#include "identifier_state.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <driftflow/batch.hpp>
#include <driftflow/state_buffer.hpp>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace model_identifier {
namespace {

constexpr std::uint32_t kChannels = 2;
constexpr std::uint32_t kChannel = 1;

// A two-channel stream cut into batches of uneven sizes, with metadata a
// restored batch must carry: a first index that does not start at 0,
// timestamps, a rate that is not a short decimal, a unit per channel.
class Stream {
 public:
  Stream() {
    const std::vector<std::size_t> sizes = {1, 37, 64, 250, 13, 100, 99, 7, 300, 129};
    std::uint64_t index = 5000;
    double x = 0.0;
    for (std::size_t n : sizes) {
      driftflow::OutputBatch b = pool_.allocate(n, kChannels);
      for (std::size_t i = 0; i < n; ++i) {
        x = 0.9 * x + std::sin(static_cast<double>(index + i) * 0.7) / 3.0;
        b.values()[i * kChannels] = static_cast<double>(index + i);
        b.values()[i * kChannels + 1] = x;
        channel_.push_back(x);
      }
      b.set_first_index(index);
      b.set_first_timestamp_ns(1'700'000'000'000'000'000 + static_cast<std::int64_t>(index) * 7);
      b.set_sample_rate_hz(100.0 / 3.0);
      b.set_unit("m/s^2,rad/s");
      b.set_label("imu");
      batches_.push_back(b.release());
      index += n;
    }
  }
  std::size_t size() const { return batches_.size(); }
  const driftflow::Batch& operator[](std::size_t k) const { return *batches_[k]; }
  const std::vector<double>& channel() const { return channel_; }

 private:
  driftflow::BatchPool pool_;  // outlives the batches below
  std::vector<driftflow::BatchPtr> batches_;
  std::vector<double> channel_;
};

// A result with the kinds of numbers identify.json holds: the window's
// values, integers of both signs, and doubles that a text round trip would
// not keep (NaN, -0, subnormal, 17 digits).
nlohmann::json stand_in(std::span<const double> x, std::size_t begin) {
  double sum = 0;
  for (double v : x) sum += v;
  return {{"begin", begin},
          {"n", x.size()},
          {"lag", -3},
          {"sum", sum},
          {"x", std::vector<double>(x.begin(), x.end())},
          {"nan", std::numeric_limits<double>::quiet_NaN()},
          {"minus_zero", -0.0},
          {"tiny", std::numeric_limits<double>::denorm_min()},
          {"third", 1.0 / 3.0}};
}

// What leaves the node: the released batches in order, and the windows.
struct Emitted {
  std::vector<BatchCopy> sent;
  std::vector<std::size_t> window_begins;
};

// The node's on_batch() and finish(), with the stand-in identification.
void on_batch(IdentifierState& s, const WindowPlan& plan, const driftflow::Batch& b, Emitted& run) {
  s.append(b);
  if (plan.window == 0) return;
  while (const auto begin = s.next_window()) {
    s.add_result(stand_in(s.values(*begin, plan.window), *begin));
    run.window_begins.push_back(*begin);
    s.window_done(*begin);
  }
  s.pop_released([&](const HeldBatch& h) { run.sent.push_back(h.copy()); });
}

void finish(IdentifierState& s, const WindowPlan& plan, Emitted& run) {
  if (plan.window == 0) {
    s.add_result(stand_in(s.values(0, s.samples_seen()), 0));
    run.window_begins.push_back(0);
  }
  s.release_all();
  s.pop_released([&](const HeldBatch& h) { run.sent.push_back(h.copy()); });
}

// identify.json as finish() builds it.
std::string report(const IdentifierState& s) {
  nlohmann::json out = s.results().back();
  out["windows"] = s.results();
  return out.dump(1);
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

void expect_same_batches(const std::vector<BatchCopy>& a, const std::vector<BatchCopy>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE("batch " + std::to_string(i));
    EXPECT_EQ(a[i].channels, b[i].channels);
    EXPECT_EQ(std::memcmp(&a[i].sample_rate_hz, &b[i].sample_rate_hz, sizeof(double)), 0);
    EXPECT_EQ(a[i].unit, b[i].unit);
    EXPECT_EQ(a[i].label, b[i].label);
    EXPECT_EQ(a[i].first_index, b[i].first_index);
    EXPECT_EQ(a[i].first_timestamp_ns, b[i].first_timestamp_ns);
    EXPECT_TRUE(same_bits(a[i].values, b[i].values));
  }
}

std::vector<std::byte> saved(const IdentifierState& s) {
  driftflow::StateBuffer out;
  s.save(out);
  return out.take();
}

class IdentifierStateRoundTrip : public ::testing::TestWithParam<WindowPlan> {};

TEST_P(IdentifierStateRoundTrip, RestoredAndFedTheRestEqualsAnUninterruptedRun) {
  const WindowPlan plan = GetParam();
  const Stream stream;
  IdentifierState whole(plan, kChannel);
  Emitted expected;
  for (std::size_t k = 0; k < stream.size(); ++k) on_batch(whole, plan, stream[k], expected);
  finish(whole, plan, expected);
  ASSERT_FALSE(whole.results().empty());
  // Every window got the values of its samples (a hop longer than the
  // window skips the samples between).
  for (std::size_t w = 0; w < expected.window_begins.size(); ++w) {
    const std::size_t begin = expected.window_begins[w];
    const std::size_t n = plan.window == 0 ? stream.channel().size() : plan.window;
    const auto& x = whole.results()[w]["x"];
    ASSERT_EQ(x.size(), n);
    for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(x[i].get<double>(), stream.channel()[begin + i]);
  }

  for (std::size_t stop = 0; stop <= stream.size(); ++stop) {
    SCOPED_TRACE("checkpoint after batch " + std::to_string(stop));
    IdentifierState before(plan, kChannel);
    Emitted run;
    for (std::size_t k = 0; k < stop; ++k) on_batch(before, plan, stream[k], run);
    const auto bytes = saved(before);
    IdentifierState resumed(plan, kChannel);
    driftflow::StateBytesReader in(bytes);
    resumed.restore(in);
    EXPECT_EQ(saved(resumed), bytes);  // nothing lost, nothing added
    for (std::size_t k = stop; k < stream.size(); ++k) on_batch(resumed, plan, stream[k], run);
    finish(resumed, plan, run);
    expect_same_batches(expected.sent, run.sent);
    EXPECT_EQ(expected.window_begins, run.window_begins);
    EXPECT_EQ(report(whole), report(resumed));
    EXPECT_EQ(whole.first_index(), resumed.first_index());
    EXPECT_EQ(whole.unit(), resumed.unit());
    EXPECT_EQ(resumed.held(), 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(WindowModes, IdentifierStateRoundTrip,
                         ::testing::Values(WindowPlan{0, false, 1},     // whole record
                                           WindowPlan{100, false, 50},  // tumbling
                                           WindowPlan{100, true, 30},   // sliding
                                           WindowPlan{100, true, 170},  // hop > window
                                           WindowPlan{64, true, 64}),   // hop = window
                         [](const ::testing::TestParamInfo<WindowPlan>& info) {
                           const WindowPlan& p = info.param;
                           if (p.window == 0) return std::string("WholeRecord");
                           return std::string(p.sliding ? "Sliding" : "Tumbling") +
                                  std::to_string(p.window) + "Hop" + std::to_string(p.hop);
                         });

TEST(IdentifierState, AbandonedWindowsComeBack) {
  const WindowPlan plan{100, false, 50};
  IdentifierState s(plan, kChannel);
  s.add_abandoned("stop requested during the ARMA fits of the window of samples 0..99");
  IdentifierState resumed(plan, kChannel);
  const auto bytes = saved(s);
  driftflow::StateBytesReader in(bytes);
  resumed.restore(in);
  EXPECT_EQ(resumed.abandoned(), s.abandoned());
}

TEST(IdentifierState, ShortLongOrForeignStateIsRefused) {
  const WindowPlan plan{100, true, 30};
  const Stream stream;
  IdentifierState s(plan, kChannel);
  Emitted run;
  for (std::size_t k = 0; k < 5; ++k) on_batch(s, plan, stream[k], run);
  auto bytes = saved(s);
  auto restore = [&](const std::vector<std::byte>& b, std::uint32_t channel) {
    IdentifierState fresh(plan, channel);
    driftflow::StateBytesReader in(b);
    fresh.restore(in);
  };
  auto shorter = bytes;
  shorter.pop_back();
  EXPECT_THROW(restore(shorter, kChannel), std::runtime_error);
  auto longer = bytes;
  longer.push_back(std::byte{0});
  EXPECT_THROW(restore(longer, kChannel), std::runtime_error);
  // A channel the held batches do not have.
  EXPECT_THROW(restore(bytes, 5), std::runtime_error);
  EXPECT_NO_THROW(restore(bytes, kChannel));
}

}  // namespace
}  // namespace model_identifier
