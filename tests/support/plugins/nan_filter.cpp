// Test filter: passes samples through, except that sample `at` becomes NaN,
// on `out` (which must carry finite values) and on `marked` (which declares
// that it may carry non-finite ones): what the engine's finite check sees.
#include <driftflow/plugin.hpp>
#include <limits>

namespace {
using namespace driftflow;

constexpr Input<Samples> kIn{"in"};
constexpr Output<Samples> kOut{"out", 0, /*optional=*/true};
constexpr Output<Samples> kMarked{"marked", 1, /*optional=*/true};

class NanFilter : public Node {
 public:
  explicit NanFilter(const Params& p)
      : at_(static_cast<std::uint64_t>(p.get<std::int64_t>("at"))) {}

  void on_batch(PortIndex, const Batch& batch, Context& ctx) override {
    const bool here = at_ >= batch.first_index() && at_ < batch.first_index() + batch.samples();
    for (const auto& port : {kOut, kMarked}) {
      if (!ctx.connected(port)) continue;
      if (!here) {
        ctx.forward(port, batch);
        continue;
      }
      OutputBatch copy = ctx.modify(port, batch);
      copy.values()[(at_ - batch.first_index()) * batch.channels()] =
          std::numeric_limits<double>::quiet_NaN();
      ctx.emit(port, std::move(copy));
    }
  }

 private:
  std::uint64_t at_;
};

PluginInfo describe() {
  PluginInfo info;
  info.name = "test_nan";
  info.version = "0.0.1";
  info.summary = "test: pass-through that turns one sample into NaN";
  info.ports = {port(kIn, "samples"), port(kOut, "the samples, one NaN (finite required)"),
                port(kMarked, "the samples, one NaN (non-finite allowed)").allow_non_finite()};
  info.params = {param("at", ParamType::kInt, "0", "index of the sample made NaN").range(0, 1e12)};
  return info;
}
}  // namespace

DRIFTFLOW_PLUGIN(describe,
                 [](const driftflow::Params& p) { return std::make_unique<NanFilter>(p); })
