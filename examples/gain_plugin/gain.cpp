// gain: multiplies every sample by a constant. A complete driftflow plugin.
#include <driftflow/plugin.hpp>

namespace {

constexpr driftflow::Input<driftflow::Samples> kIn{"in"};
constexpr driftflow::Output<driftflow::Samples> kOut{"out"};

class Gain : public driftflow::Node {
 public:
  explicit Gain(const driftflow::Params& p) : factor_(p.get<double>("factor")) {}

  void on_batch(driftflow::PortIndex, const driftflow::Batch& in,
                driftflow::Context& ctx) override {
    auto out = ctx.modify(kOut, in);  // in place when this node is the only reader
    for (double& v : out.values()) v *= factor_;
    ctx.emit(kOut, std::move(out));
  }

 private:
  double factor_;
};

driftflow::PluginInfo describe() {
  using namespace driftflow;
  PluginInfo info;
  info.name = "gain";
  info.version = "2.0.0";
  info.summary = "Multiplies every sample by a constant";
  info.ports = {port(kIn, "samples"), port(kOut, "samples * factor")};
  info.params = {param("factor", ParamType::kDouble, "1.0", "the gain").range(-1e6, 1e6)};
  return info;
}

}  // namespace

DRIFTFLOW_PLUGIN(describe, [](const driftflow::Params& p) { return std::make_unique<Gain>(p); })
