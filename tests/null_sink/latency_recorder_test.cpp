// The latency statistics of null_sink. Percentile references are from
// numpy 1.24.2 (Debian python3-numpy), numpy.percentile(v, q) with its
// default linear method, for v = [5, 1, 9, 3, 7, 2, 8, 4.5, 100, 0.25]:
// q=50 -> 4.75, q=99 -> 91.81000000000002, q=90 -> 18.099999999999966.
#include "latency_recorder.hpp"

#include <gtest/gtest.h>

namespace {

using null_sink::LatencyRecorder;

std::vector<double> reference_values() { return {5, 1, 9, 3, 7, 2, 8, 4.5, 100, 0.25}; }

TEST(Percentile, MatchesNumpyLinear) {
  auto v = reference_values();
  EXPECT_DOUBLE_EQ(null_sink::percentile(v, 50), 4.75);
  v = reference_values();
  EXPECT_DOUBLE_EQ(null_sink::percentile(v, 99), 91.81000000000002);
  v = reference_values();
  EXPECT_DOUBLE_EQ(null_sink::percentile(v, 90), 18.099999999999966);
  v = reference_values();
  EXPECT_DOUBLE_EQ(null_sink::percentile(v, 0), 0.25);
  EXPECT_DOUBLE_EQ(null_sink::percentile(v, 100), 100);
  std::vector<double> one{3.5};
  EXPECT_DOUBLE_EQ(null_sink::percentile(one, 99), 3.5);
}

// Closed form: 3 samples at 1 kHz from t = 1000 ns; the last is stamped
// 1000 + 2e6 ns, so arriving at 3'001'000 ns is 1000 us late.
TEST(LatencyRecorder, MeasuresFromTheLastSampleOfTheBatch) {
  LatencyRecorder recorder;
  EXPECT_TRUE(recorder.add(1000, 3, 1000.0, 3'001'000));
  const auto s = recorder.summary();
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->batches, 1u);
  EXPECT_DOUBLE_EQ(s->p50_us, 1000.0);
  EXPECT_DOUBLE_EQ(s->max_us, 1000.0);
}

TEST(LatencyRecorder, SummaryOfManyBatchesUsesTheSamePercentiles) {
  LatencyRecorder recorder;
  for (double us : reference_values()) {
    ASSERT_TRUE(recorder.add(0, 1, 100.0, static_cast<std::int64_t>(us * 1000)));
  }
  const auto s = recorder.summary();
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->batches, 10u);
  EXPECT_DOUBLE_EQ(s->p50_us, 4.75);
  EXPECT_NEAR(s->p99_us, 91.81, 1e-9);
  EXPECT_DOUBLE_EQ(s->max_us, 100);
  EXPECT_DOUBLE_EQ(s->mean_us, 139.75 / 10);
}

// A file's timestamps start at 0 (stream time): against the monotonic
// clock they are hours "late" or in the future; neither is a latency.
TEST(LatencyRecorder, RefusesTimestampsFromAnotherClock) {
  LatencyRecorder recorder;
  EXPECT_FALSE(recorder.add(5'000'000, 1, 100.0, 1'000'000));                      // in the future
  EXPECT_FALSE(recorder.add(0, 1, 100.0, std::int64_t{200'000} * 1'000'000'000));  // 2 days
  EXPECT_EQ(recorder.rejected(), 2u);
  EXPECT_FALSE(recorder.summary().has_value());
}

TEST(LatencyRecorder, CountsWhatItHasNoRoomFor) {
  LatencyRecorder recorder(2);
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(recorder.add(0, 1, 100.0, 1000 * (i + 1)));
  EXPECT_EQ(recorder.skipped(), 3u);
  ASSERT_TRUE(recorder.summary().has_value());
  EXPECT_EQ(recorder.summary()->batches, 2u);
}

// A checkpoint's copy of what was recorded, put into a fresh recorder,
// gives the summary and counts of one that never stopped.
TEST(LatencyRecorder, RestoredRecordsGiveTheUninterruptedSummary) {
  LatencyRecorder whole(6), first(6);
  const auto add = [](LatencyRecorder& r, int i) {
    r.add(0, 1, 100.0, i % 4 == 3 ? -1 : 1000 * (i * 7 % 11 + 1));  // every 4th rejected
  };
  for (int i = 0; i < 12; ++i) add(whole, i);
  for (int i = 0; i < 5; ++i) add(first, i);
  LatencyRecorder second(6);
  second.restore(first.latencies_us(), first.skipped(), first.rejected());
  for (int i = 5; i < 12; ++i) add(second, i);
  EXPECT_EQ(second.latencies_us(), whole.latencies_us());
  EXPECT_EQ(second.skipped(), whole.skipped());
  EXPECT_EQ(second.rejected(), whole.rejected());
  ASSERT_TRUE(second.summary().has_value());
  EXPECT_EQ(second.summary()->p99_us, whole.summary()->p99_us);
  EXPECT_EQ(second.summary()->mean_us, whole.summary()->mean_us);
  LatencyRecorder small(2);
  EXPECT_THROW(small.restore(whole.latencies_us(), 0, 0), std::runtime_error);
}

}  // namespace
