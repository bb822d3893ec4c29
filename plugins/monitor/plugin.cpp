// monitor: a live view of running streams in a browser. Takes any of the
// graph's streams (in0, in1, ...) and model streams (model0, ...); every
// monitor node of one address shows on one page (monitor_hub.hpp), and
// the graph never waits for a viewer. `driftflow run GRAPH --monitor
// HOST:PORT` puts one on every stream of a graph.
#include <chrono>
#include <cstdio>
#include <driftflow/plugin.hpp>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "listen_address.hpp"
#include "monitor_hub.hpp"
#include "page.hpp"

namespace {

using driftflow::Batch;
using driftflow::Context;
using driftflow::PortIndex;

constexpr PortIndex kMaxStreams = 64;
constexpr PortIndex kMaxModels = 8;

std::vector<std::string> comma_list(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    const auto first = item.find_first_not_of(' ');
    const auto last = item.find_last_not_of(' ');
    items.push_back(first == std::string::npos ? "" : item.substr(first, last - first + 1));
  }
  return items;
}

nlohmann::json model_json(const driftflow::msg::ModelUpdate& m) {
  return {{"ar", std::vector<double>(m.ar().begin(), m.ar().end())},
          {"ma", std::vector<double>(m.ma().begin(), m.ma().end())},
          {"constant", m.constant()},
          {"innovation_variance", m.innovation_variance()},
          {"process_variance", m.process_variance()},
          {"measurement_variance", m.measurement_variance()},
          {"mean", m.mean()},
          {"aic", m.aic()},
          {"bic", m.bic()},
          {"window_first_index", m.window_first_index()},
          {"window_samples", m.window_samples()}};
}

monitor::BatchView view_of(const Batch& batch) {
  return {batch.first_index(),    batch.first_timestamp_ns(),
          batch.sample_rate_hz(), batch.channels(),
          batch.values(),         &batch.unit(),
          &batch.label()};
}

// One node's inputs, mapped onto the streams of the hub it joins.
class MonitorNode : public driftflow::Node {
 public:
  explicit MonitorNode(const driftflow::Params& p)
      : stream_names_(comma_list(p.get<std::string>("streams"))),
        model_names_(comma_list(p.get<std::string>("model_streams"))),
        linger_(std::chrono::duration<double>(p.get<double>("linger_s"))) {
    for (const auto& name : comma_list(p.get<std::string>("network_streams"))) {
      network_.insert(name);
    }
    monitor::HubOptions options;
    options.graph = p.get<std::string>("graph");
    options.stream_defaults.window_s = p.get<double>("window_s");
    options.stream_defaults.plot_points =
        static_cast<std::size_t>(p.get<std::int64_t>("plot_points"));
    options.stream_defaults.saturation_run =
        static_cast<std::uint64_t>(p.get<std::int64_t>("saturation_run"));
    options.analysis_queue = static_cast<std::size_t>(p.get<std::int64_t>("analysis_queue"));
    const auto address = monitor::parse_listen_address(p.get<std::string>("listen"));
    options.server.host = address.host;
    options.server.port = address.port;
    options.server.refresh = std::chrono::milliseconds(p.get<std::int64_t>("refresh_ms"));
    options.server.token = p.get<std::string>("token");
    const bool beyond_loopback = !monitor::is_loopback(address.host);
    if (beyond_loopback && options.server.token.empty()) {
      options.server.token = monitor::random_token();
    }
    options.page = p.get<std::string>("page");
    const auto joined = monitor::MonitorHub::join(options);
    hub_ = joined.hub;
    hub_->member_joined();
    // Named streams are listed from the start, "waiting" until data comes.
    for (PortIndex k = 0; k < stream_names_.size() && k < kMaxStreams; ++k) {
      if (!stream_names_[k].empty())
        streams_[k] = hub_->add_stream(stream_names_[k], network_.count(stream_names_[k]) > 0);
    }
    if (joined.started) {
      // Printed before any sample flows, so a viewer can open it at once.
      std::fprintf(stderr, "monitor: open %s%s\n", hub_->server().url().c_str(),
                   beyond_loopback ? " (reachable beyond this host; the token is required)" : "");
      std::fflush(stderr);
    }
  }

  void on_batch(PortIndex port, const Batch& batch, Context&) override {
    const std::int64_t now = monitor::monotonic_ns();
    auto it = streams_.find(port);
    if (it == streams_.end()) {
      const std::string name = batch.label().empty() ? "in" + std::to_string(port) : batch.label();
      it = streams_.emplace(port, hub_->add_stream(name, network_.count(name) > 0)).first;
    }
    hub_->add_batch(it->second, view_of(batch), now);
  }

  void on_model(PortIndex port, const driftflow::msg::ModelUpdate& model, Context&) override {
    auto it = models_.find(port);
    if (it == models_.end()) {
      const std::size_t k = port - kMaxStreams;
      const std::string name = k < model_names_.size() && !model_names_[k].empty()
                                   ? model_names_[k]
                                   : "model" + std::to_string(k);
      it = models_.emplace(port, hub_->add_model_stream(name)).first;
    }
    hub_->add_model(it->second, model_json(model));
  }

  void on_input_end(PortIndex port, Context&) override {
    if (const auto it = streams_.find(port); it != streams_.end()) hub_->end_stream(it->second);
  }

  // A monitor writes no result: it shows what flows now. It takes part in
  // checkpoints with no state of its own, so a checkpointed capture can be
  // watched; after a resume its figures start from the resumed samples.
  bool can_checkpoint() const override { return true; }

  void finish(Context& ctx) override {
    const auto done = hub_->member_finished();
    if (!done.last) return;
    if (linger_.count() > 0) {
      ctx.log("every stream has ended; serving the final figures for " +
              std::to_string(linger_.count()) + " s more (Ctrl-C ends sooner)");
      const auto until = std::chrono::steady_clock::now() + linger_;
      while (std::chrono::steady_clock::now() < until && !ctx.stop_requested()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    }
    hub_->close_viewers(std::chrono::seconds(1));
    ctx.log(done.summary);
  }

 private:
  std::vector<std::string> stream_names_, model_names_;
  std::set<std::string> network_;
  std::chrono::duration<double> linger_;
  std::shared_ptr<monitor::MonitorHub> hub_;
  std::map<PortIndex, monitor::MonitorHub::StreamId> streams_, models_;
};

std::string check_params(const driftflow::Params& p) {
  try {
    monitor::parse_listen_address(p.get<std::string>("listen"));
  } catch (const std::invalid_argument& e) {
    return std::string("listen: ") + e.what();
  }
  return {};
}

driftflow::PluginInfo describe() {
  using namespace driftflow;
  PluginInfo info;
  info.name = "monitor";
  info.version = "1.0.0";
  info.summary = "Live view of streams in a browser: rates, gaps, latency, saturation, plots";
  for (PortIndex k = 0; k < kMaxStreams; ++k) {
    info.ports.push_back(port_spec<Samples>("in" + std::to_string(k), PortDirection::kInput,
                                            kOptional,
                                            k == 0 ? "a stream to show (in0 .. in63)" : "", k));
  }
  for (PortIndex k = 0; k < kMaxModels; ++k) {
    info.ports.push_back(port_spec<Model>(
        "model" + std::to_string(k), PortDirection::kInput, kOptional,
        k == 0 ? "a model stream to show (model0 .. model7)" : "", kMaxStreams + k));
  }
  info.params = {
      param("listen", ParamType::kString, "127.0.0.1:8088",
            "HOST:PORT to serve on (PORT alone: 127.0.0.1; port 0: any free one, printed). An "
            "address beyond loopback (0.0.0.0, a LAN address) needs a token"),
      param("token", ParamType::kString, "",
            "secret every request must carry (?token=); when bound beyond loopback and not "
            "given, a random one is made and printed with the address"),
      param("graph", ParamType::kString, "", "graph name shown on the page"),
      param("page", ParamType::kString, "",
            "monitor nodes with the same listen address and page share one page (with port 0, "
            "only when they name the same page); --monitor gives each run its own"),
      param("streams", ParamType::kString, "",
            "names of the streams on in0, in1, ... (comma-separated); default: each batch's "
            "label"),
      param("model_streams", ParamType::kString, "", "names of the streams on model0, ..."),
      param("network_streams", ParamType::kString, "",
            "streams that arrive over the network: their latency (arrival minus the sender's "
            "timestamp, both the host's monotonic clock: sender and receiver on one host) is "
            "shown"),
      param("refresh_ms", ParamType::kInt, "250", "how often viewers get new figures")
          .range(20, 60000),
      param("window_s", ParamType::kDouble, "10",
            "seconds of data behind min/max/mean and the time plot")
          .range(0.01, 86400),
      param("plot_points", ParamType::kInt, "400", "points of the time plot (each a min and a max)")
          .range(10, 10000),
      param("saturation_run", ParamType::kInt, "10",
            "this many identical samples at the extreme seen so far count as stuck at a rail")
          .range(2, 1e12),
      param("analysis_queue", ParamType::kInt, "65536",
            "values (samples x channels) queued for the statistics and plots, 8 bytes each (the "
            "default, 512 KiB, stays in cache); beyond that, batches are left out of them until "
            "the queue drains (every batch is still counted)")
          .range(1, 1e9),
      param("linger_s", ParamType::kDouble, "0",
            "after every input has ended, keep serving the final figures this long")
          .range(0, 86400)};
  info.description =
      "Serves one page (GET /), the figures as JSON (GET /snapshot.json) and a WebSocket "
      "(GET /ws) that pushes them every refresh_ms. Per stream: samples, nominal and measured "
      "rate, gaps in the sample index with their ranges, min/max/mean over the last window_s, "
      "values stuck at a rail, latency percentiles for network streams, a decimated time plot "
      "(min/max per point) and an Allan deviation over what has arrived (non-overlapping, "
      "octave tau, first channel). Nodes that publish live figures (ar_kalman: gain, phi, q, "
      "r) and model streams (the identifier's latest model) are shown too. A viewer that "
      "cannot keep up gets fewer updates; the graph never waits for one.";
  info.check_params = check_params;
  return info;
}

}  // namespace

DRIFTFLOW_PLUGIN(describe,
                 [](const driftflow::Params& p) { return std::make_unique<MonitorNode>(p); })
