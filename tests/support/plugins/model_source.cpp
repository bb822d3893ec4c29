// Test source of ModelUpdate messages, for message-kind checks.
#include <driftflow/plugin.hpp>

namespace {
using namespace driftflow;

constexpr Output<Model> kModel{"model"};

class ModelSource : public Node {
 public:
  bool produce(Context& ctx) override {
    msg::ModelUpdate model;
    model.add_ar(0.5);
    ctx.emit(kModel, model);
    return false;
  }
};

PluginInfo describe() {
  PluginInfo info;
  info.name = "test_model_source";
  info.version = "0.0.2";
  info.summary = "test: emits one ModelUpdate";
  info.ports = {port(kModel, "a model")};
  return info;
}
}  // namespace

DRIFTFLOW_PLUGIN(describe, [](const driftflow::Params&) { return std::make_unique<ModelSource>(); })
