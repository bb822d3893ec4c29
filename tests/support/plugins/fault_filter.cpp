// Test filter: passes samples through, and throws where it is told to
// (constructor, a batch after N samples, end of stream).
#include <driftflow/plugin.hpp>

namespace {
using namespace driftflow;

constexpr Input<Samples> kIn{"in"};
constexpr Output<Samples> kOut{"out"};

enum class FailIn { kNone, kConstructor, kBatch, kFinish };

class FaultFilter : public Node {
 public:
  explicit FaultFilter(const Params& p)
      : where_(p.get_enum<FailIn>("fail_in")),
        after_(static_cast<std::uint64_t>(p.get<std::int64_t>("after"))) {
    if (where_ == FailIn::kConstructor) throw std::runtime_error("injected fault in constructor");
  }

  void on_batch(PortIndex, const Batch& batch, Context& ctx) override {
    seen_ += batch.samples();
    if (where_ == FailIn::kBatch && seen_ > after_) {
      throw std::runtime_error("injected fault after " + std::to_string(seen_) + " samples");
    }
    ctx.forward(kOut, batch);
  }

  void finish(Context&) override {
    if (where_ == FailIn::kFinish) throw std::runtime_error("injected fault at end of stream");
  }

 private:
  FailIn where_;
  std::uint64_t after_;
  std::uint64_t seen_ = 0;
};

PluginInfo describe() {
  PluginInfo info;
  info.name = "test_fault";
  info.version = "0.0.2";
  info.summary = "test: pass-through that throws on request";
  info.ports = {port(kIn, "samples"), port(kOut, "the same samples")};
  info.params = {
      param("fail_in", ParamType::kString, "none", "where to throw")
          .one_of({"none", "constructor", "batch", "finish"}),
      param("after", ParamType::kInt, "0", "samples before a batch fault").range(0, 1e12),
      param("gain", ParamType::kDouble, "1.0", "unused; for parameter tests").range(0, 10),
      param("taps", ParamType::kDoubleList, "", "unused; for parameter tests")};
  return info;
}
}  // namespace

DRIFTFLOW_PLUGIN(describe,
                 [](const driftflow::Params& p) { return std::make_unique<FaultFilter>(p); })
