// The allan_sink's end-of-stream work on a long 6-axis IMU record: per
// channel the octave-grid overlapping Allan deviation, the read-outs and the
// IEEE 952/1293 noise fit, at 200 Hz for 1 and 8 hours (5.76e6 samples per
// channel, 3.5e7 in all). Reports the time per sample and the process's
// peak resident memory against the size of the record itself: the curve
// takes over each channel's storage, so the peak stays near one record.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "allan_curve.hpp"
#include "allan_summary.hpp"
#include "noise_fit.hpp"

namespace {

constexpr double kRateHz = 200.0;
constexpr int kChannels = 6;

// White noise plus a random walk, xorshift + sum of uniforms: cheap and
// deterministic; the fit's cost does not depend on the exact noise.
std::vector<double> channel(std::size_t n, std::uint64_t seed) {
  std::vector<double> y;
  y.reserve(n + 1);  // as the sink's buffers: room for the phase's extra point
  std::uint64_t s = 0x2545F4914F6CDD1Dull ^ (seed * 0x9E3779B97F4A7C15ull);
  double walk = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    double acc = 0.0;
    for (int k = 0; k < 4; ++k) {
      s ^= s << 13, s ^= s >> 7, s ^= s << 17;
      acc += static_cast<double>(s >> 11) * 0x1.0p-53;
    }
    walk += 1e-6 * (acc - 2.0);
    y.push_back(1.5e-3 * std::sqrt(kRateHz) * (acc - 2.0) + walk);
  }
  return y;
}

double peak_rss_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

void BM_ImuNoiseSixAxes(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0) * 3600 * kRateHz);
  for (auto _ : state) {
    state.PauseTiming();
    std::vector<std::vector<double>> record;
    for (int c = 0; c < kChannels; ++c) record.push_back(channel(n, c));
    state.ResumeTiming();
    for (auto& y : record) {
      auto curve = allan::compute_curve(std::move(y), kRateHz, {});
      benchmark::DoNotOptimize(allan::summarize(curve));
      benchmark::DoNotOptimize(allan::fit_noise_model(curve));
    }
  }
  const double samples = static_cast<double>(n) * kChannels;
  state.counters["hours"] = static_cast<double>(state.range(0));
  state.counters["samples"] = samples;
  state.counters["ns_per_sample"] = benchmark::Counter(
      samples, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["record_MiB"] = samples * sizeof(double) / (1024.0 * 1024.0);
  state.counters["peak_rss_MiB"] = peak_rss_mib();
}
BENCHMARK(BM_ImuNoiseSixAxes)->Arg(1)->Arg(8)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
