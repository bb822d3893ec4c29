// array_source: streams an array a program offered under `key`
// (driftflow/array_exchange.hpp): from Python, a numpy array given to
// Graph.add_node(..., array=a) or Graph.feed(NODE, a). The array is read in
// place; each batch is one copy of its rows into the engine's pool.
#include <algorithm>
#include <cstring>
#include <driftflow/array_exchange.hpp>
#include <driftflow/plugin.hpp>
#include <optional>
#include <stdexcept>

namespace {

using namespace driftflow;

constexpr Output<Samples> kOut{"out"};

class ArraySource : public Node {
 public:
  explicit ArraySource(const Params& p)
      : rate_(p.get<double>("sample_rate_hz")),
        batch_size_(static_cast<std::size_t>(p.get<std::int64_t>("batch_size"))),
        unit_(p.get<std::string>("unit")),
        label_(p.get<std::string>("label")) {
    const std::string key = p.get<std::string>("key");
    auto offered = key.empty() ? std::nullopt : arrays::take(key);
    if (!offered) {
      throw std::runtime_error(
          "no array to stream: an array_source is fed by the program that runs the graph "
          "(Graph.feed(node, array) in Python)" +
          (key.empty() ? std::string() : ", and none is offered under key '" + key + "'"));
    }
    array_ = std::move(*offered);
  }

  bool produce(Context& ctx) override {
    if (ctx.stop_requested() || next_ >= array_.samples) return false;
    const std::size_t n = std::min(batch_size_, array_.samples - next_);
    OutputBatch batch = ctx.allocate(kOut, n, array_.channels);
    batch.set_sample_rate_hz(rate_);
    batch.set_first_index(next_);
    batch.set_first_timestamp_ns(
        static_cast<std::int64_t>(static_cast<double>(next_) / rate_ * 1e9 + 0.5));
    batch.set_unit(unit_);
    batch.set_label(label_);
    std::memcpy(batch.values().data(), array_.values + next_ * array_.channels,
                n * array_.channels * sizeof(double));
    ctx.emit(kOut, std::move(batch));
    next_ += n;
    return next_ < array_.samples;
  }

  // The engine stops calling produce() once a stop is requested, so the
  // array not streamed to its end says the run was stopped.
  void finish(Context& ctx) override {
    if (next_ >= array_.samples) return;
    const std::string why = "array stopped after " + std::to_string(next_) + " of " +
                            std::to_string(array_.samples) + " samples";
    ctx.log(why + " (stop requested)");
    ctx.mark_partial(why);
  }

 private:
  double rate_;
  std::size_t batch_size_;
  std::string unit_;
  std::string label_;
  arrays::SourceArray array_;
  std::size_t next_ = 0;
};

PluginInfo describe() {
  PluginInfo info;
  info.name = "array_source";
  info.version = "1.0.0";
  info.summary = "Streams an array the program running the graph offers (numpy from Python)";
  info.ports = {port(kOut, "the array's rows, one sample each").unit_from_param("unit")};
  info.params = {
      param("key", ParamType::kString, "",
            "key the array is offered under (the program running the graph sets it)"),
      param("sample_rate_hz", ParamType::kDouble, "100", "sample rate of the array, Hz")
          .range(1e-9, 1e12),
      param("batch_size", ParamType::kInt, "4096", "samples per batch").range(1, 1 << 22),
      param("unit", ParamType::kString, "", "unit of the values, e.g. m/s^2"),
      param("label", ParamType::kString, "", "label carried by every batch"),
  };
  info.description =
      "  Index i is row i, its time i / sample_rate_hz (each batch's first to the nanosecond).\n"
      "  Stopped early (Ctrl-C), the run is"
      " published as partial.";
  return info;
}

}  // namespace

DRIFTFLOW_PLUGIN(describe,
                 [](const driftflow::Params& p) { return std::make_unique<ArraySource>(p); })
