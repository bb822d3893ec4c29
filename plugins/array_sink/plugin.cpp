// array_sink: gathers a stream in memory for the program that runs the
// graph and deposits it under `key` at the end (driftflow/array_exchange.hpp):
// from Python, every array_sink's stream comes back from Graph.run() as
// numpy arrays (values, index, time), and a callback given to
// Graph.on_batch(node, f) sees each batch as it arrives (a live plot).
#include <driftflow/array_exchange.hpp>
#include <driftflow/plugin.hpp>

namespace {

using namespace driftflow;

constexpr Input<Samples> kIn{"in"};

class ArraySink : public Node {
 public:
  explicit ArraySink(const Params& p)
      : key_(p.get<std::string>("key")),
        // Without a key (a graph run by the command line) nobody collects.
        keep_(p.get<bool>("keep") && !key_.empty()),
        callback_(arrays::callback(key_)) {}

  void on_batch(PortIndex, const Batch& batch, Context&) override {
    if (callback_) callback_(batch);
    if (!keep_) return;
    if (!shaped_) {
      shaped_ = true;
      stream_.channels = batch.channels();
      stream_.sample_rate_hz = batch.sample_rate_hz();
      stream_.unit = batch.unit();
      stream_.label = batch.label();
    }
    const auto values = batch.values();
    stream_.values.insert(stream_.values.end(), values.begin(), values.end());
    const double rate = batch.sample_rate_hz();
    const double t0 = static_cast<double>(batch.first_timestamp_ns()) * 1e-9;
    for (std::size_t i = 0; i < batch.samples(); ++i) {
      stream_.index.push_back(batch.first_index() + i);
      stream_.time_s.push_back(rate > 0 ? t0 + static_cast<double>(i) / rate : t0);
    }
  }

  void finish(Context& ctx) override {
    ctx.log("gathered " + std::to_string(stream_.index.size()) + " samples");
    if (keep_) arrays::deposit(key_, std::move(stream_));
  }

 private:
  std::string key_;
  bool keep_;
  arrays::BatchCallback callback_;
  arrays::CollectedStream stream_;
  bool shaped_ = false;
};

PluginInfo describe() {
  PluginInfo info;
  info.name = "array_sink";
  info.version = "1.0.0";
  info.summary = "Gathers a stream in memory for the program running the graph (numpy in Python)";
  info.ports = {port(kIn, "stream to gather")};
  info.params = {
      param("key", ParamType::kString, "",
            "key the stream is deposited under (the program running the graph sets it; empty: "
            "count only)"),
      param("keep", ParamType::kBool, "true",
            "gather the samples (false: only call the program's per-batch callback)"),
  };
  info.description =
      "  Index and time are kept per sample, so a stream with gaps (a network capture) comes\n"
      "  back with the indices it had.";
  return info;
}

}  // namespace

DRIFTFLOW_PLUGIN(describe,
                 [](const driftflow::Params& p) { return std::make_unique<ArraySink>(p); })
