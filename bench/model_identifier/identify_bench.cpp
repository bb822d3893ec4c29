// Cost of the identification of a 12,000-sample record: the whole study
// (ADF n/c/ct, ACF/PACF, the 4x4x2 ARMA grid, residual test), one ARMA fit
// and the ADF tests alone. The record is the first 12,000 samples of the
// centered Z axis of shared/data/repoimu_tstick_static_100hz.csv (as
// statsmodels_bench.py beside this file uses), or, when the data folder is
// absent, a seeded AR(1) 0.0316 series.
//
// With DRIFTFLOW_IDENTIFY_SERIES=name=file,name=file (one value per line),
// the whole identification of each of those series is registered as well
// (BM_Identify/<name>, and BM_IdentifyNoRestarts/<name> without the
// perturbed restarts): ratio_table.py beside this file writes the series,
// times statsmodels on them and runs this in the same run.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <string>

#include "adf.hpp"
#include "arma_fit.hpp"
#include "identify.hpp"

namespace {

constexpr std::size_t kSamples = 12000;

std::vector<double> record() {
  std::vector<double> x;
  std::ifstream in(std::string(DRIFTFLOW_SHARED_DATA_DIR) + "/repoimu_tstick_static_100hz.csv");
  std::string line;
  for (int i = 0; i < 2 && std::getline(in, line); ++i) {
  }
  while (x.size() < kSamples && std::getline(in, line)) {
    std::stringstream fields(line);
    std::string field;
    for (int c = 1; c <= 8 && std::getline(fields, field, ';'); ++c) {
    }
    x.push_back(std::stod(field));
  }
  if (x.size() < kSamples) {
    x.assign(kSamples, 0.0);
    std::mt19937_64 rng(1);
    std::normal_distribution<double> e(0.0, 0.008);
    for (std::size_t t = 1; t < kSamples; ++t) x[t] = 0.0316 * x[t - 1] + e(rng);
  }
  double mean = 0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  for (double& v : x) v -= mean;
  return x;
}

const std::vector<double>& data() {
  static const std::vector<double> x = record();
  return x;
}

void per_sample(benchmark::State& state) {
  state.counters["ns_per_sample"] = benchmark::Counter(
      static_cast<double>(kSamples) * 1e-9,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_IdentifyWholeRecord(benchmark::State& state) {
  model_identifier::IdentifyOptions options;  // 4x4x2 grid, ADF x3, 40 lags
  for (auto _ : state) benchmark::DoNotOptimize(model_identifier::identify(data(), options));
  per_sample(state);
}
BENCHMARK(BM_IdentifyWholeRecord)->Unit(benchmark::kMillisecond);

void BM_FitArma11WithConstant(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(model_identifier::fit_arma(data(), 1, 1, true));
  per_sample(state);
}
BENCHMARK(BM_FitArma11WithConstant)->Unit(benchmark::kMillisecond);

void BM_AdfThreeForms(benchmark::State& state) {
  using model_identifier::AdfRegression;
  for (auto _ : state) {
    for (auto r : {AdfRegression::kNone, AdfRegression::kConstant, AdfRegression::kConstantTrend}) {
      model_identifier::AdfOptions o;
      o.regression = r;
      benchmark::DoNotOptimize(model_identifier::adf_test(data(), o));
    }
  }
  per_sample(state);
}
BENCHMARK(BM_AdfThreeForms)->Unit(benchmark::kMillisecond);

void register_series_from_environment() {
  const char* list = std::getenv("DRIFTFLOW_IDENTIFY_SERIES");
  if (list == nullptr) return;
  std::stringstream items(list);
  for (std::string item; std::getline(items, item, ',');) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) continue;
    auto x = std::make_shared<std::vector<double>>();
    std::ifstream in(item.substr(eq + 1));
    for (double v; in >> v;) x->push_back(v);
    if (x->empty()) continue;
    // BM_Identify: the defaults; BM_IdentifyNoRestarts: without the
    // perturbed restarts (restarts = false, driftflow identify --no-restarts).
    for (const bool restarts : {true, false}) {
      benchmark::RegisterBenchmark(
          ((restarts ? "BM_Identify/" : "BM_IdentifyNoRestarts/") + item.substr(0, eq)).c_str(),
          [x, restarts](benchmark::State& state) {
            model_identifier::IdentifyOptions options;
            options.restarts = restarts;
            for (auto _ : state) {
              benchmark::DoNotOptimize(model_identifier::identify(*x, options));
            }
          })
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  register_series_from_environment();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
