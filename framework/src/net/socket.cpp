#include "net/socket.hpp"

#include <atomic>
#include <cstring>

namespace driftflow::net {
namespace {

std::string monitor_endpoint() {
  static std::atomic<unsigned> counter{0};
  return "inproc://driftflow-net-monitor/" + std::to_string(counter++);
}

}  // namespace

PeerSocket::PeerSocket(zmq::context_t& context, const StreamConfig& config, Role role,
                       ZapHandler* zap, std::function<void(const std::string&)> log)
    : config_(config),
      log_(std::move(log)),
      socket_(context, config.bind ? zmq::socket_type::router : zmq::socket_type::dealer),
      monitor_(context, zmq::socket_type::pair) {
  set_common_options(socket_, config);
  if (config.bind) {
    // Refuse to drop silently at the high-water mark: send says EAGAIN
    // (try later) or EHOSTUNREACH (peer gone) instead.
    socket_.set(zmq::sockopt::router_mandatory, true);
  } else if (role == Role::kSender) {
    // Queue nothing for a peer that is not there: a message is written
    // only into a live, handshaken connection.
    socket_.set(zmq::sockopt::immediate, true);
  }
  // Neither IMMEDIATE nor a receive high-water mark on a receiver: both
  // trip libzmq 4.3 failures (docs/network.md, "Protocol"). The
  // receiver's queue is bounded by the sender's replay buffer instead.
  if (role == Role::kReceiver) {
    socket_.set(zmq::sockopt::rcvhwm, 0);
  }

  configure_security(socket_, config, zap);
  const std::string monitor = monitor_endpoint();
  const int events = ZMQ_EVENT_HANDSHAKE_SUCCEEDED | ZMQ_EVENT_DISCONNECTED |
                     ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL | ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL |
                     ZMQ_EVENT_HANDSHAKE_FAILED_AUTH;
  if (zmq_socket_monitor(socket_.handle(), monitor.c_str(), events) != 0) {
    throw zmq::error_t();
  }
  monitor_.set(zmq::sockopt::linger, 0);
  monitor_.connect(monitor);
  try {
    if (config.bind) {
      socket_.bind(config.endpoint);
      endpoint_ = socket_.get(zmq::sockopt::last_endpoint);
    } else {
      socket_.connect(config.endpoint);
      endpoint_ = config.endpoint;
    }
  } catch (const zmq::error_t& e) {
    throw std::runtime_error("network stream '" + config.stream + "': cannot " +
                             (config.bind ? "bind " : "connect to ") + config.endpoint + ": " +
                             e.what());
  }
}

PeerSocket::~PeerSocket() { zmq_socket_monitor(socket_.handle(), nullptr, 0); }

bool PeerSocket::receive(Incoming& in) {
  std::vector<zmq::message_t> frames;
  // Undecodable messages are counted and skipped until a good one or none.
  while (true) {
    frames.clear();
    bool whole = false;
    while (true) {
      zmq::message_t frame;
      if (!socket_.recv(frame, zmq::recv_flags::dontwait)) break;
      const bool more = frame.more();
      frames.push_back(std::move(frame));
      if (!more) {
        whole = true;
        break;
      }
    }
    if (frames.empty()) return false;
    if (!whole) {  // cut short by a dropped connection: never a message
      ++malformed;
      continue;
    }
    std::size_t at = 0;
    in.route.clear();
    if (config_.bind) in.route = frames[at++].to_string();
    in.has_payload = false;
    in.bytes = 0;
    for (const auto& f : frames) in.bytes += f.size();
    if (at >= frames.size() || !parse_header(frames[at], in.header)) {
      ++malformed;
      continue;
    }
    if (at + 1 < frames.size()) {
      in.payload = std::move(frames[at + 1]);
      in.has_payload = true;
    }
    return true;
  }
}

PeerSocket::SendResult PeerSocket::send(const std::string& route, const wire::WireHeader& header,
                                        zmq::message_t* payload, std::size_t* bytes) {
  zmq::message_t head = header_frame(header);
  if (bytes != nullptr) *bytes = head.size() + (payload ? payload->size() : 0);
  try {
    if (config_.bind) {
      zmq::message_t id(route.data(), route.size());
      if (!socket_.send(id, zmq::send_flags::sndmore | zmq::send_flags::dontwait)) {
        return SendResult::kBusy;
      }
    }
    const auto flags = payload ? zmq::send_flags::sndmore : zmq::send_flags::none;
    if (!socket_.send(head, flags | zmq::send_flags::dontwait)) return SendResult::kBusy;
    if (payload) {
      zmq::message_t copy;
      copy.copy(*payload);  // the replay buffer keeps the original
      socket_.send(copy, zmq::send_flags::none);
    }
  } catch (const zmq::error_t& e) {
    if (e.num() == EHOSTUNREACH) return SendResult::kGone;
    throw;
  }
  return SendResult::kSent;
}

std::vector<PeerSocket::Event> PeerSocket::events() {
  std::vector<Event> out;
  while (true) {
    zmq::message_t event;
    if (!monitor_.recv(event, zmq::recv_flags::dontwait)) break;
    zmq::message_t address;
    if (event.more()) (void)monitor_.recv(address, zmq::recv_flags::none);
    if (event.size() < 2) continue;
    std::uint16_t id = 0;
    std::memcpy(&id, event.data(), sizeof id);
    switch (id) {
      case ZMQ_EVENT_HANDSHAKE_SUCCEEDED:
        out.push_back(Event::kHandshake);
        break;
      case ZMQ_EVENT_DISCONNECTED:
        out.push_back(Event::kDisconnected);
        break;
      case ZMQ_EVENT_HANDSHAKE_FAILED_AUTH:
      case ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL:
      case ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL:
        if (const auto line = repeated_.pass(
                "network stream '" + config_.stream + "': handshake with a peer on " +
                    address.to_string() + " failed (" +
                    (id == ZMQ_EVENT_HANDSHAKE_FAILED_AUTH ? "authentication refused"
                     : config_.secure() ? "peer without CURVE or wrong server key"
                                        : "peer uses CURVE, this stream is insecure") +
                    ")",
                std::chrono::steady_clock::now())) {
          log_(*line);
        }
        break;
      default:
        break;
    }
  }
  return out;
}

void PeerSocket::add_poll_items(std::vector<zmq::pollitem_t>& items, bool want_input) {
  items.push_back({socket_.handle(), 0, static_cast<short>(want_input ? ZMQ_POLLIN : 0), 0});
  items.push_back({monitor_.handle(), 0, ZMQ_POLLIN, 0});
}

}  // namespace driftflow::net
