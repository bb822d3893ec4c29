// gain: multiplies every sample by a constant. A complete driftflow plugin.
#include <driftflow/plugin.hpp>

using namespace driftflow;
constexpr Input<Samples> kIn{"in"};
constexpr Output<Samples> kOut{"out"};

struct Gain : Node {
  explicit Gain(const Params& p) : factor(p.get<double>("factor")) {}
  void on_batch(PortIndex, const Batch& in, Context& ctx) override {
    auto out = ctx.modify(kOut, in);  // in place when this node is the only reader
    for (double& v : out.values()) v *= factor;
    ctx.emit(kOut, std::move(out));
  }
  // No state between batches: it takes part in checkpoints with nothing to save.
  bool can_checkpoint() const override { return true; }
  const double factor;
};

PluginInfo describe() {
  PluginInfo info;
  info.name = "gain";
  info.version = "2.0.0";
  info.summary = "Multiplies every sample by a constant";
  info.ports = {port(kIn, "samples"), port(kOut, "samples * factor")};
  info.params = {param("factor", ParamType::kDouble, "1.0", "the gain").range(-1e6, 1e6)};
  return info;
}

DRIFTFLOW_PLUGIN(describe, [](const Params& p) { return std::make_unique<Gain>(p); })
