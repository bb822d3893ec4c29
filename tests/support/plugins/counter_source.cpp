// Test source: emits samples whose value equals their index, so any loss,
// duplicate or reordering downstream is visible in the numbers.
#include <chrono>
#include <driftflow/plugin.hpp>
#include <thread>

namespace {
using namespace driftflow;

constexpr Output<Samples> kOut{"out"};

class CounterSource : public Node {
 public:
  explicit CounterSource(const Params& p)
      : total_(static_cast<std::uint64_t>(p.get<std::int64_t>("samples"))),
        batch_(static_cast<std::uint64_t>(p.get<std::int64_t>("batch_size"))),
        sleep_ms_(p.get<std::int64_t>("sleep_ms")) {}

  bool produce(Context& ctx) override {
    if (next_ >= total_) return false;
    const std::uint64_t end = std::min(total_, next_ + batch_);
    OutputBatch batch = ctx.allocate(kOut, end - next_, 1);
    batch.set_sample_rate_hz(100);
    batch.set_first_index(next_);
    batch.set_first_timestamp_ns(static_cast<std::int64_t>(next_) * 10'000'000);
    auto values = batch.values();
    for (std::uint64_t i = next_; i < end; ++i) values[i - next_] = static_cast<double>(i);
    ctx.emit(kOut, std::move(batch));
    next_ = end;
    if (sleep_ms_ > 0) std::this_thread::sleep_for(std::chrono::milliseconds(sleep_ms_));
    return true;
  }

 private:
  std::uint64_t total_;
  std::uint64_t batch_;
  std::int64_t sleep_ms_;
  std::uint64_t next_ = 0;
};

PluginInfo describe() {
  PluginInfo info;
  info.name = "test_counter";
  info.version = "0.0.2";
  info.summary = "test: emits 0, 1, 2, ... as samples";
  info.ports = {port(kOut, "the counter")};
  info.params = {param("samples", ParamType::kInt, "1000", "how many").range(0, 1e12),
                 param("batch_size", ParamType::kInt, "64", "per message").range(1, 1e6),
                 param("sleep_ms", ParamType::kInt, "0", "pause after each batch").range(0, 1e4)};
  return info;
}
}  // namespace

DRIFTFLOW_PLUGIN(describe,
                 [](const driftflow::Params& p) { return std::make_unique<CounterSource>(p); })
