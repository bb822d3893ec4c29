// Cost of the engine's check that an emitted batch is finite (one pass per
// batch a node emits, framework/src/engine/finite_scan.hpp), per sample, at
// the batch sizes the graphs use; the chain of bench_graphs costs a few ns
// per sample and node, which is what this adds to.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "engine/finite_scan.hpp"

namespace {

void BM_FiniteScan(benchmark::State& state) {
  std::vector<double> values(static_cast<std::size_t>(state.range(0)));
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = -9.8 + 1e-3 * std::sin(0.1 * i);
  for (auto _ : state) {
    benchmark::DoNotOptimize(values.data());
    bool finite = driftflow::all_finite(values);
    benchmark::DoNotOptimize(finite);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_FiniteScan)->ArgName("samples")->Arg(64)->Arg(1024)->Arg(4096);

}  // namespace
BENCHMARK_MAIN();
