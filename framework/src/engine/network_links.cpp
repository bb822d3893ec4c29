#include "engine/network_links.hpp"

#include "driftflow/result_file.hpp"
#include "net/receiver.hpp"
#include "net/security.hpp"
#include "net/sender.hpp"

namespace driftflow {

NetworkLinks::NetworkLinks(zmq::context_t& context, RunShared& shared, const ResolvedGraph& graph,
                           int high_water_mark)
    : context_(context), shared_(shared), high_water_mark_(high_water_mark) {
  std::vector<net::StreamConfig> configs;
  std::vector<bool> outputs;
  for (const auto& [name, stream] : graph.streams) {
    if (!stream.network_binding) continue;
    const bool output = stream.producer.has_value();
    configs.push_back(
        net::resolve_binding(graph.config.network(*stream.network_binding), output, graph.name));
    outputs.push_back(output);
  }
  bool secure_bind = false;
  for (const auto& c : configs) secure_bind = secure_bind || (c.secure() && c.bind);
  // One ZAP handler per context, and only when some stream needs one.
  if (secure_bind) zap_ = std::make_unique<net::ZapHandler>(context, shared.log);
  for (std::size_t i = 0; i < configs.size(); ++i) {
    if (outputs[i]) {
      senders_.push_back(std::make_unique<net::NetworkSender>(context, std::move(configs[i]),
                                                              shared, zap_.get(), high_water_mark));
    } else {
      receivers_.push_back(std::make_unique<net::NetworkReceiver>(context, std::move(configs[i]),
                                                                  shared, zap_.get()));
    }
  }
}

NetworkLinks::~NetworkLinks() { finish(); }

bool NetworkLinks::empty() const { return senders_.empty() && receivers_.empty(); }

zmq::socket_t NetworkLinks::producer_link(const std::string& stream) {
  for (auto& s : senders_) {
    if (s->config().stream == stream) return s->producer_link(high_water_mark_);
  }
  throw std::logic_error("no network sender for stream '" + stream + "'");
}

bool NetworkLinks::sends_float32(const std::string& stream) const {
  for (const auto& s : senders_) {
    if (s->config().stream == stream) return s->config().float32;
  }
  return false;
}

void NetworkLinks::add_consumer(const std::string& stream, const std::string& endpoint) {
  for (auto& r : receivers_) {
    if (r->config().stream == stream) return r->add_consumer(endpoint, high_water_mark_);
  }
  throw std::logic_error("no network receiver for stream '" + stream + "'");
}

std::vector<std::string> NetworkLinks::sent_streams() const {
  std::vector<std::string> streams;
  for (const auto& s : senders_) streams.push_back(s->config().stream);
  return streams;
}

void NetworkLinks::take_part_in_checkpoints(StreamCheckpoints& checkpoints,
                                            std::size_t first_sender) {
  for (auto& r : receivers_) r->take_part_in_checkpoints(checkpoints, checkpoints.committed());
  for (std::size_t k = 0; k < senders_.size(); ++k) {
    senders_[k]->take_part_in_checkpoints(checkpoints, first_sender + k);
  }
}

void NetworkLinks::restore_position(const std::string& stream,
                                    std::span<const std::byte> position) {
  for (auto& r : receivers_) {
    if (r->config().stream == stream) return r->restore_position(position);
  }
  for (auto& s : senders_) {
    if (s->config().stream == stream) return s->restore_position(position);
  }
  throw std::logic_error("no network receiver for stream '" + stream + "'");
}

void NetworkLinks::start() {
  if (zap_) zap_->start();
  for (auto& s : senders_) s->start();
  for (auto& r : receivers_) r->start();
}

void NetworkLinks::finish() {
  if (empty()) return;
  for (auto& s : senders_) s->join();
  for (auto& r : receivers_) r->join();
  std::string json = "{\"network\": [";
  bool first = true;
  for (auto& s : senders_) {
    json += (first ? "\n  " : ",\n  ") +
            net::to_json(s->config().stream, "sent", s->endpoint(), s->stats());
    first = false;
  }
  for (auto& r : receivers_) {
    json += (first ? "\n  " : ",\n  ") +
            net::to_json(r->config().stream, "received", r->endpoint(), r->stats());
    first = false;
  }
  json += "\n]}\n";
  try {
    const auto dir = shared_.output_dir.empty() ? std::filesystem::path("out") : shared_.output_dir;
    std::filesystem::create_directories(dir);
    write_file_atomically(dir / "network.json", json);
  } catch (const std::exception& e) {
    shared_.log(std::string("[net] cannot write network statistics: ") + e.what());
  }
  senders_.clear();
  receivers_.clear();
  zap_.reset();
}

}  // namespace driftflow
