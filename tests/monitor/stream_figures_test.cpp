// StreamCounts and StreamAnalysis: the figures the live view shows, from
// batches whose counts, gaps and extremes are known by construction.
#include "stream_figures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace {

const std::string kUnit = "m/s^2";
const std::string kLabel = "accel";

monitor::BatchView view(std::uint64_t first, const std::vector<double>& values,
                        std::uint32_t channels = 1, double rate = 100) {
  monitor::BatchView v;
  v.first_index = first;
  v.sample_rate_hz = rate;
  v.channels = channels;
  v.values = values;
  v.unit = &kUnit;
  v.label = &kLabel;
  return v;
}

// Both halves of a stream's figures, fed the same batches.
struct Figures {
  monitor::StreamCounts counts;
  monitor::StreamAnalysis analysis;
  explicit Figures(const monitor::StreamSettings& s) : counts(s), analysis(s) {}
  void add(const monitor::BatchView& batch, std::int64_t arrival_ns) {
    counts.add(batch, arrival_ns);
    analysis.add(batch);
  }
  nlohmann::json snapshot(std::int64_t now_ns) const {
    nlohmann::json j;
    counts.describe(j, now_ns);
    analysis.describe(j);
    return j;
  }
};

std::vector<double> ramp(std::size_t n, double start = 0) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = start + static_cast<double>(i);
  return v;
}

TEST(StreamMonitor, CountsSamplesAndGapsWithTheirRanges) {
  Figures m(monitor::StreamSettings{.name = "accel"});
  const auto a = ramp(100), b = ramp(50), c = ramp(10);
  m.add(view(0, a), 0);
  m.add(view(150, b), 1'000'000);  // 100..149 missing
  m.add(view(200, c), 2'000'000);  // contiguous
  m.add(view(205, c), 3'000'000);  // overlaps: a repeat, not a gap
  const auto j = m.snapshot(3'000'000);
  EXPECT_EQ(j["samples"], 170);
  EXPECT_EQ(j["batches"], 4);
  EXPECT_EQ(j["gaps"]["count"], 1);
  EXPECT_EQ(j["gaps"]["missing"], 50);
  EXPECT_EQ(j["gaps"]["repeats"], 1);
  ASSERT_EQ(j["gaps"]["recent"].size(), 1u);
  EXPECT_EQ(j["gaps"]["recent"][0][0], 100);
  EXPECT_EQ(j["gaps"]["recent"][0][1], 149);
  EXPECT_EQ(j["unit"], kUnit);
  EXPECT_EQ(j["nominal_rate_hz"], 100.0);
}

TEST(StreamMonitor, MeasuredRateIsSamplesOverArrivalTime) {
  Figures m(monitor::StreamSettings{.name = "s"});
  const auto batch = ramp(50);
  // 50 samples every 0.5 s: 100 samples/s between the first and last arrival.
  for (int k = 0; k < 5; ++k) m.add(view(50u * k, batch), k * 500'000'000LL);
  const auto j = m.snapshot(2'000'000'000LL);
  EXPECT_DOUBLE_EQ(j["measured_rate_hz"].get<double>(), 200.0 / 2.0);
  EXPECT_DOUBLE_EQ(j["since_last_batch_s"].get<double>(), 0.0);
}

TEST(StreamMonitor, WindowCoversTheLastSecondsPerChannel) {
  // 100 Hz, 1 s window: after 300 samples of a ramp in two channels the
  // window holds the last 100 (plus at most a batch).
  Figures m(monitor::StreamSettings{.name = "s", .window_s = 1.0});
  for (int k = 0; k < 30; ++k) {
    std::vector<double> two(20);
    for (int i = 0; i < 10; ++i) {
      two[2 * i] = 10.0 * k + i;
      two[2 * i + 1] = -(10.0 * k + i);
    }
    m.add(view(10u * k, two, 2), k);
  }
  const auto j = m.snapshot(30);
  const auto held = j["window"]["samples"].get<std::uint64_t>();
  EXPECT_GE(held, 100u);
  EXPECT_LE(held, 110u);
  const auto& ch = j["window"]["channels"];
  EXPECT_EQ(ch[0]["max"], 299.0);
  EXPECT_EQ(ch[0]["min"], 300.0 - static_cast<double>(held));
  EXPECT_EQ(ch[1]["min"], -299.0);
  EXPECT_DOUBLE_EQ(ch[0]["mean"].get<double>(), 299.0 - (static_cast<double>(held) - 1) / 2);
}

TEST(StreamMonitor, ValuesStuckAtTheRailAreReported) {
  Figures m(monitor::StreamSettings{.name = "s", .saturation_run = 10});
  std::vector<double> v = ramp(50);
  m.add(view(0, v), 0);
  std::vector<double> clipped(25, 49.0);  // the maximum so far, repeated
  m.add(view(50, clipped), 1);
  const auto j = m.snapshot(2);
  ASSERT_EQ(j["saturation"].size(), 1u);
  EXPECT_EQ(j["saturation"][0]["value"], 49.0);
  // The run is 26 samples long (49 ends the ramp, then 25 more).
  EXPECT_EQ(j["saturation"][0]["longest_run"], 26);
  EXPECT_EQ(j["saturation"][0]["stuck_samples"], 26);
  EXPECT_TRUE(j["saturation"][0]["stuck_now"].get<bool>());
}

TEST(StreamMonitor, RepeatsInsideTheRangeAreNotSaturation) {
  Figures m(monitor::StreamSettings{.name = "s", .saturation_run = 10});
  m.add(view(0, std::vector<double>{-5, 5}), 0);
  m.add(view(2, std::vector<double>(40, 1.0)), 1);  // flat, but not at an extreme
  EXPECT_TRUE(m.snapshot(2)["saturation"].empty());
}

TEST(StreamMonitor, TraceHoldsMinAndMaxPerBucket) {
  // 100 Hz, 10 s window, 100 points: 10 samples per point.
  Figures m(monitor::StreamSettings{.name = "s", .window_s = 10, .plot_points = 100});
  const auto v = ramp(2000);
  m.add(view(0, v), 0);
  const auto j = m.snapshot(1);
  const auto& t = j["trace"];
  EXPECT_EQ(t["bucket_samples"], 10);
  ASSERT_EQ(t["index"].size(), 100u);  // the most recent 100 points
  EXPECT_EQ(t["index"][0], 1000);
  EXPECT_EQ(t["channels"][0]["min"][0], 1000.0);
  EXPECT_EQ(t["channels"][0]["max"][0], 1009.0);
  EXPECT_EQ(t["channels"][0]["max"][99], 1999.0);
}

TEST(StreamMonitor, LatencyOnlyForNetworkStreams) {
  monitor::StreamSettings local{.name = "local"};
  monitor::StreamSettings remote{.name = "remote", .network = true};
  Figures a(local), b(remote);
  const std::vector<double> values(11, 0.0);
  for (int k = 0; k < 4; ++k) {
    // The last sample is taken 0.1 s after the first (100 Hz); it arrives
    // 2 ms after that, plus k ms.
    auto v = view(11u * k, values);
    v.first_timestamp_ns = 1'000'000'000LL * k;
    const std::int64_t arrival = v.first_timestamp_ns + 100'000'000 + 2'000'000 + k * 1'000'000;
    a.add(v, arrival);
    b.add(v, arrival);
  }
  EXPECT_TRUE(a.snapshot(0)["latency_us"].is_null());
  const auto l = b.snapshot(0)["latency_us"];
  EXPECT_NEAR(l["p50"].get<double>(), 3500.0, 1e-6);
  EXPECT_NEAR(l["max"].get<double>(), 5000.0, 1e-6);
}

}  // namespace

namespace {

TEST(StreamMonitor, SkippedBatchesAreCountedNotAnalysed) {
  monitor::StreamSettings settings{.name = "s"};
  monitor::StreamCounts counts(settings);
  monitor::StreamAnalysis analysis(settings);
  const auto a = ramp(100), b = ramp(100, 1000);
  counts.add(view(0, a), 0);
  analysis.add(view(0, a));
  counts.add(view(100, b), 1);
  counts.skip_analysis(100);  // the analysis thread never got it
  nlohmann::json j;
  counts.describe(j, 2);
  analysis.describe(j);
  EXPECT_EQ(j["samples"], 200);
  EXPECT_EQ(j["analysed_samples"], 100);
  EXPECT_EQ(counts.analysis_skipped(), 100u);
  EXPECT_EQ(j["window"]["channels"][0]["max"], 99.0);  // b never reached the statistics
}

}  // namespace

namespace {

TEST(StreamMonitor, AfterACountRestartGapsAreStillFound) {
  Figures m(monitor::StreamSettings{.name = "s"});
  const auto v = ramp(100);
  m.add(view(0, v), 0);
  m.add(view(100, v), 1);
  m.add(view(0, v), 2);    // the sender started again
  m.add(view(150, v), 3);  // 100..149 missing after the restart
  const auto j = m.snapshot(4);
  EXPECT_EQ(j["gaps"]["repeats"], 1);
  EXPECT_EQ(j["gaps"]["count"], 1);
  EXPECT_EQ(j["gaps"]["recent"][0][0], 100);
  EXPECT_EQ(j["gaps"]["recent"][0][1], 149);
}

TEST(StreamMonitor, MeasuredRateFallsWhenTheStreamFallsSilent) {
  Figures m(monitor::StreamSettings{.name = "s", .window_s = 10});
  const auto batch = ramp(50);
  for (int k = 0; k < 5; ++k) m.add(view(50u * k, batch), k * 500'000'000LL);
  // 200 samples after the first arrival, 2 s later: 100/s at 2 s; at 4 s
  // the same samples over 4 s; 10 s after the last batch, nothing.
  EXPECT_DOUBLE_EQ(m.snapshot(2'000'000'000LL)["measured_rate_hz"].get<double>(), 100.0);
  EXPECT_DOUBLE_EQ(m.snapshot(4'000'000'000LL)["measured_rate_hz"].get<double>(), 50.0);
  EXPECT_DOUBLE_EQ(m.snapshot(12'000'000'000LL)["measured_rate_hz"].get<double>(), 0.0);
  // Once it has ended, the rate it had while it flowed.
  m.counts.end();
  EXPECT_DOUBLE_EQ(m.snapshot(12'000'000'000LL)["measured_rate_hz"].get<double>(), 100.0);
}

TEST(StreamMonitor, ALargeBatchIsCutToTheWindow) {
  // A 1 s window at 100 Hz (100 samples, slices of 2) and one batch of 5000.
  Figures m(monitor::StreamSettings{.name = "s", .window_s = 1.0});
  m.add(view(0, ramp(5000)), 0);
  const auto j = m.snapshot(1);
  EXPECT_EQ(j["window"]["samples"], 100);
  EXPECT_EQ(j["window"]["channels"][0]["min"], 4900.0);
  EXPECT_EQ(j["window"]["channels"][0]["max"], 4999.0);
}

TEST(StreamMonitor, NoAllanPairStraddlesAHole) {
  // Two runs of 64 samples of +1, -1, ... with a hole between them. Level
  // 0 compares neighbours within each run only: 63 + 63 pairs, each a
  // difference of 2 (AVAR(1) = 2, ADEV = sqrt 2). Across the hole the
  // second run starts at -1 after the first ended at -1: a straddling
  // pair would have added a difference of 0.
  monitor::StreamAnalysis a(monitor::StreamSettings{.name = "s"});
  std::vector<double> run(64);
  for (int i = 0; i < 64; ++i) run[i] = i % 2 == 0 ? 1.0 : -1.0;
  std::vector<double> second(run.rbegin(), run.rend());  // starts at -1
  a.add(view(0, run));
  a.add(view(100, second));
  nlohmann::json j;
  a.describe(j);
  EXPECT_DOUBLE_EQ(j["allan"]["adev"][0].get<double>(), std::sqrt(2.0));
}

}  // namespace
