// Per-sample cost of the static-drift kernels: centering modes, the AR
// Kalman filter (adaptive / steady gain, p = 1, 2, 3, and p = 6 on the
// bounded-dynamic path), and the simulator that feeds them.
// Counter ns_per_sample = wall time per processed sample. BM_DependentMultiplyAdd
// is the latency limit of a one-step scalar recurrence, the yardstick of the
// steady AR(1) filter (which beats it by blocking eight samples per step).
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "centering.hpp"
#include "kalman_filter.hpp"
#include "mems_sim.hpp"

namespace {

constexpr std::size_t kBatch = 4096;

std::vector<double> signal(std::size_t n) {
  mems_sim::SimConfig c;
  c.samples = n;
  c.bias = -9.80665;
  c.white_density = 0.005;
  c.ar_drift = {0.0316, 0.06};
  std::vector<double> v(n);
  mems_sim::Simulator(c).generate(v, n);
  return v;
}

void per_sample(benchmark::State& state, std::size_t samples_per_iteration) {
  state.counters["ns_per_sample"] = benchmark::Counter(
      static_cast<double>(samples_per_iteration) * 1e-9,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(samples_per_iteration));
}

void BM_Centering(benchmark::State& state, centering::Mode mode) {
  const auto input = signal(kBatch);
  std::vector<double> work(kBatch);
  centering::Config c;
  c.mode = mode;
  c.first_samples = 1000;
  c.time_constant_s = 10;
  c.sample_rate_hz = 100;
  c.fixed_values = {-9.80665};
  centering::Centering ctr(c);
  if (!ctr.ready()) {  // all / first: the mean pass is part of the cost
    ctr.observe(input);
    ctr.finalize();
  }
  work = input;
  for (auto _ : state) {
    // Fixed and running modes rewrite the batch in place, as in a graph; the
    // values drift by the mean each round, which costs the same.
    if (mode == centering::Mode::kAll || mode == centering::Mode::kFirst) work = input;
    if (mode == centering::Mode::kAll) {
      centering::Centering all(c);
      all.observe(work);
      all.finalize();
      all.apply(work);
    } else {
      ctr.apply(work);
    }
    benchmark::DoNotOptimize(work.data());
  }
  per_sample(state, kBatch);
}
BENCHMARK_CAPTURE(BM_Centering, all_two_pass, centering::Mode::kAll);
BENCHMARK_CAPTURE(BM_Centering, first_n, centering::Mode::kFirst);
BENCHMARK_CAPTURE(BM_Centering, running_cumulative, centering::Mode::kRunningCumulative);
BENCHMARK_CAPTURE(BM_Centering, running_exponential, centering::Mode::kRunningExponential);
BENCHMARK_CAPTURE(BM_Centering, fixed, centering::Mode::kFixed);

std::vector<double> phi_of_order(int p) {
  switch (p) {
    case 1:
      return {0.0316};
    case 2:
      return {1.2, -0.5};
    case 3:
      return {0.5, 0.2, -0.3};
    default:
      return {0.3, 0.1, 0.05, 0.02, 0.01, 0.01};
  }
}

void BM_ArKalman(benchmark::State& state, ar_kalman::Gain gain) {
  const int p = static_cast<int>(state.range(0));
  ar_kalman::FilterOptions o;
  o.gain = gain;
  auto f = ar_kalman::make_filter({phi_of_order(p), 0.0036, 0.0025}, o);
  auto z = signal(kBatch);
  for (double& x : z) x += 9.80665;
  std::vector<double> out(kBatch);
  for (auto _ : state) {
    f->run(z, out, {}, kBatch, 1, 0);
    benchmark::DoNotOptimize(out.data());
  }
  per_sample(state, kBatch);
  state.SetLabel("p=" + std::to_string(p));
}
BENCHMARK_CAPTURE(BM_ArKalman, adaptive, ar_kalman::Gain::kAdaptive)
    ->Arg(1)
    ->Arg(2)
    ->Arg(3)
    ->Arg(6);
BENCHMARK_CAPTURE(BM_ArKalman, steady, ar_kalman::Gain::kSteady)->Arg(1)->Arg(2)->Arg(3)->Arg(6);

// The latency limit of a scalar recurrence: one multiply and one add
// per sample, each waiting for the previous sample's result (x = a x + u).
// BM_ArKalman/steady/1 divided by this is its fraction of the limit.
void BM_DependentMultiplyAdd(benchmark::State& state) {
  const auto u = signal(kBatch);
  std::vector<double> out(kBatch);
  double x = 0;
  const double a = 0.7;
  for (auto _ : state) {
    for (std::size_t i = 0; i < kBatch; ++i) {
      x = a * x + u[i];
      out[i] = x;
    }
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  per_sample(state, kBatch);
}
BENCHMARK(BM_DependentMultiplyAdd);

void BM_MemsSim(benchmark::State& state) {
  mems_sim::SimConfig c;
  c.samples = 1ull << 62;
  c.white_density = 0.005;
  c.ar_drift = {0.0316, 0.06};
  c.bias_instability = {{0.998, 0.005}, {0.9998, 0.005}};
  c.rate_random_walk = 1e-4;
  c.quantization_step = 0.0095768;
  mems_sim::Simulator sim(c);
  std::vector<double> out(kBatch);
  for (auto _ : state) {
    sim.generate(out, kBatch);
    benchmark::DoNotOptimize(out.data());
  }
  per_sample(state, kBatch);
  state.SetLabel("all terms (white, AR, 2 GM, RRW, quantization)");
}
BENCHMARK(BM_MemsSim);

}  // namespace

BENCHMARK_MAIN();
