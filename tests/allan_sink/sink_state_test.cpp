// allan_sink's checkpoint state: a record saved part-way, restored into a
// fresh one and fed the rest is bit for bit the record of a run that never
// stopped, and so is its curve; damaged state is refused.
#include "sink_state.hpp"

#include <gtest/gtest.h>

#include <cstddef>
#include <cstring>
#include <driftflow/state_buffer.hpp>
#include <stdexcept>
#include <vector>

#include "allan_curve.hpp"
#include "test_noise.hpp"

namespace {

using allan::Stream;
using allan::Streams;

// Two streams as on_batch() starts them: port 0 with three channels,
// port 2 with one.
Streams started() {
  Streams s;
  Stream& imu = s[0].emplace();
  imu.label = "ax,ay,az";
  imu.unit = "m/s^2";
  imu.rate = 1.0 / 3.0 * 300.0;  // not a short decimal: its bits must survive
  imu.channels = 3;
  imu.series.resize(3);
  Stream& gyro = s[2].emplace();
  gyro.label = "gz";
  gyro.unit = "rad/s";
  gyro.rate = 100.0;
  gyro.channels = 1;
  gyro.series.resize(1);
  return s;
}

// Batch k of each stream: sizes that do not divide the record evenly.
struct Feed {
  std::vector<double> imu = allan_test::white(3 * 5000, 0.02, 7, 9.8);
  std::vector<double> gyro = allan_test::random_walk(5000, 1e-4, 11);
  std::vector<std::size_t> cuts = {0, 1, 333, 1024, 2500, 2501, 4096, 5000};

  void batch(Streams& s, std::size_t k) const {
    const std::size_t from = cuts[k], to = cuts[k + 1];
    s[0]->append({imu.data() + 3 * from, 3 * (to - from)});
    s[2]->append({gyro.data() + from, to - from});
  }
  std::size_t batches() const { return cuts.size() - 1; }
};

void expect_same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
}

void expect_same(const Streams& a, const Streams& b) {
  for (std::size_t port = 0; port < a.size(); ++port) {
    ASSERT_EQ(a[port].has_value(), b[port].has_value()) << "port " << port;
    if (!a[port]) continue;
    EXPECT_EQ(a[port]->label, b[port]->label);
    EXPECT_EQ(a[port]->unit, b[port]->unit);
    EXPECT_EQ(std::memcmp(&a[port]->rate, &b[port]->rate, sizeof(double)), 0);
    ASSERT_EQ(a[port]->channels, b[port]->channels);
    ASSERT_EQ(a[port]->series.size(), b[port]->series.size());
    for (std::size_t c = 0; c < a[port]->series.size(); ++c) {
      expect_same_bits(a[port]->series[c], b[port]->series[c]);
    }
  }
}

std::vector<std::byte> saved(const Streams& s) {
  driftflow::StateBuffer out;
  allan::save_streams(s, out);
  return out.take();
}

TEST(AllanSinkState, RestoredAndFedTheRestEqualsAnUninterruptedRecord) {
  const Feed feed;
  Streams whole = started();
  for (std::size_t k = 0; k < feed.batches(); ++k) feed.batch(whole, k);

  for (std::size_t stop = 0; stop <= feed.batches(); ++stop) {
    Streams before = started();
    for (std::size_t k = 0; k < stop; ++k) feed.batch(before, k);
    const auto bytes = saved(before);
    driftflow::StateBytesReader in(bytes);
    Streams resumed = allan::restore_streams(in);
    for (std::size_t k = stop; k < feed.batches(); ++k) feed.batch(resumed, k);
    SCOPED_TRACE("checkpoint after batch " + std::to_string(stop));
    expect_same(whole, resumed);
    // What finish() computes from it, to the bit.
    const auto a = allan::compute_curve(whole[0]->series[1], whole[0]->rate, {});
    const auto b = allan::compute_curve(resumed[0]->series[1], resumed[0]->rate, {});
    ASSERT_EQ(a.points.size(), b.points.size());
    for (std::size_t i = 0; i < a.points.size(); ++i) {
      EXPECT_EQ(std::memcmp(&a.points[i].adev, &b.points[i].adev, sizeof(double)), 0);
      EXPECT_EQ(std::memcmp(&a.points[i].tau, &b.points[i].tau, sizeof(double)), 0);
    }
  }
}

TEST(AllanSinkState, NothingStartedRoundTrips) {
  const auto bytes = saved(Streams{});
  driftflow::StateBytesReader in(bytes);
  const Streams s = allan::restore_streams(in);
  for (const auto& stream : s) EXPECT_FALSE(stream.has_value());
}

TEST(AllanSinkState, ShortOrLongStateIsRefused) {
  const Feed feed;
  Streams s = started();
  feed.batch(s, 2);
  auto bytes = saved(s);
  auto shorter = bytes;
  shorter.pop_back();
  driftflow::StateBytesReader short_in(shorter);
  EXPECT_THROW(allan::restore_streams(short_in), std::runtime_error);
  bytes.push_back(std::byte{0});
  driftflow::StateBytesReader long_in(bytes);
  EXPECT_THROW(allan::restore_streams(long_in), std::runtime_error);
}

}  // namespace
