#include "net/stream_binding.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <stdexcept>

#include "net/protocol.hpp"

namespace driftflow::net {
namespace {

std::string host_name() {
  char buffer[256] = {};
  if (gethostname(buffer, sizeof buffer - 1) != 0) return "host";
  return buffer;
}

}  // namespace

std::string expand_environment(const std::string& text, const std::string& what) {
  std::string out;
  std::size_t at = 0;
  while (true) {
    const auto open = text.find("${", at);
    if (open == std::string::npos) break;
    // The matching brace: a default may hold ${...} of its own.
    std::size_t close = open + 2;
    for (int depth = 1; close < text.size(); ++close) {
      if (text.compare(close, 2, "${") == 0) {
        ++depth;
        ++close;
      } else if (text[close] == '}' && --depth == 0) {
        break;
      }
    }
    if (close >= text.size()) {
      throw std::runtime_error(what + ": unterminated ${ in '" + text + "'");
    }
    out += text.substr(at, open - at);
    std::string name = text.substr(open + 2, close - open - 2);
    // The default is expanded only when it is used: ${A:-${B}} with A set
    // needs no B.
    std::optional<std::string> fallback;
    if (const auto dash = name.find(":-"); dash != std::string::npos) {
      fallback = name.substr(dash + 2);
      name = name.substr(0, dash);
    }
    const bool valid_name = !name.empty() && !std::isdigit(static_cast<unsigned char>(name[0])) &&
                            std::all_of(name.begin(), name.end(), [](char c) {
                              return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
                            });
    if (!valid_name) {
      throw std::runtime_error(what + ": '" + name + "' in '" + text +
                               "' is not an environment variable name (letters, digits, _)");
    }
    const char* value = std::getenv(name.c_str());
    if (value != nullptr && *value != '\0') {
      out += value;
    } else if (fallback) {
      out += expand_environment(*fallback, what);
    } else {
      throw std::runtime_error(what + ": environment variable " + name + " is not set (write ${" +
                               name + ":-default} for a default)");
    }
    at = close + 1;
  }
  return out + text.substr(at);
}

StreamConfig resolve_binding(const graph::StreamBinding& binding, bool is_output,
                             const std::string& graph_name) {
  StreamConfig c;
  c.stream = binding.stream();
  const std::string where = "network stream '" + c.stream + "'";
  c.endpoint = expand_environment(binding.endpoint(), where + " endpoint");
  const bool tcp = c.endpoint.rfind("tcp://", 0) == 0;
  const bool ipc = c.endpoint.rfind("ipc://", 0) == 0;
  if (!tcp && !ipc) {
    throw std::runtime_error(where + ": endpoint '" + c.endpoint +
                             "' must start with tcp:// or ipc://");
  }
  switch (binding.mode()) {
    case graph::StreamBinding::BIND:
      c.bind = true;
      break;
    case graph::StreamBinding::CONNECT:
      c.bind = false;
      break;
    default:
      c.bind = is_output;
  }
  if (!c.bind && c.endpoint.find('*') != std::string::npos) {
    throw std::runtime_error(where + ": cannot connect to wildcard endpoint '" + c.endpoint + "'");
  }
  const std::string& bp = binding.backpressure();
  if (bp.empty() || bp == "block") {
    c.backpressure = Backpressure::kBlock;
  } else if (bp == "drop_oldest") {
    c.backpressure = Backpressure::kDropOldest;
  } else {
    throw std::runtime_error(where + ": backpressure '" + bp +
                             "' is not one of: block, drop_oldest");
  }
  if (!(binding.replay_seconds() >= 0) || !std::isfinite(binding.replay_seconds())) {
    throw std::runtime_error(where + ": replay_seconds must be positive and finite");
  }
  // ZeroMQ takes the heartbeat's interval, timeout (3 intervals) and TTL as
  // int milliseconds, and a TTL above 6553.5 s is refused by the protocol
  // (16 bits of deciseconds): bounded here so none of them wraps.
  constexpr std::uint32_t kMaxHeartbeatMs = 2'000'000;
  constexpr std::uint32_t kMaxDrainTimeoutMs = 86'400'000;
  if (binding.heartbeat_ms() > kMaxHeartbeatMs) {
    throw std::runtime_error(where + ": heartbeat_ms " + std::to_string(binding.heartbeat_ms()) +
                             " is more than " + std::to_string(kMaxHeartbeatMs) +
                             " (the peer is declared dead after 3 heartbeats; ZeroMQ's limit)");
  }
  if (binding.drain_timeout_ms() > kMaxDrainTimeoutMs) {
    throw std::runtime_error(where + ": drain_timeout_ms " +
                             std::to_string(binding.drain_timeout_ms()) + " is more than " +
                             std::to_string(kMaxDrainTimeoutMs) + " (a day)");
  }
  if (binding.replay_seconds() > 0) c.replay_seconds = binding.replay_seconds();
  if (binding.replay_bytes() > 0) c.replay_bytes = binding.replay_bytes();
  if (binding.receivers() > 0) c.receivers = binding.receivers();
  if (binding.producers() > 0) c.producers = binding.producers();
  if (binding.heartbeat_ms() > 0) c.heartbeat_ms = static_cast<int>(binding.heartbeat_ms());
  if (binding.drain_timeout_ms() > 0) {
    c.drain_timeout_ms = static_cast<int>(binding.drain_timeout_ms());
  }
  if (!binding.clock_domain().empty()) c.clock_domain = binding.clock_domain();
  c.state_file = expand_environment(binding.state_file(), where + " state_file");
  if (!c.state_file.empty() && is_output) {
    throw std::runtime_error(where + ": state_file is for input streams (the receiver's position)");
  }
  c.peer_id = expand_environment(binding.peer_id(), where + " peer_id");
  if (c.peer_id.empty()) {
    c.peer_id = host_name() + "/" + graph_name + (is_output ? "/" + c.stream : "");
  }
  if (const auto problem = peer_id_problem(c.peer_id))
    throw std::runtime_error(where + ": " + *problem);
  c.secret_key_file = expand_environment(binding.secret_key_file(), where + " secret_key_file");
  for (const auto& file : binding.trusted_key_file()) {
    c.trusted_key_files.push_back(expand_environment(file, where + " trusted_key_file"));
  }
  c.insecure = binding.insecure();
  c.float32 = binding.sample_format() == graph::StreamBinding::FLOAT32;
  if (c.float32 && !is_output) {
    throw std::runtime_error(where + ": sample_format is chosen by the sending graph (a receiver " +
                             "reads either); remove it here");
  }
  if (c.insecure && c.secure()) {
    throw std::runtime_error(where + ": says insecure: true and names a secret_key_file; pick one");
  }
  if (c.secure() && c.trusted_key_files.empty()) {
    throw std::runtime_error(where + ": secret_key_file needs trusted_key_file (" +
                             (c.bind ? "the public keys of the peers allowed in"
                                     : "the public key of the peer bound at the endpoint") +
                             ")");
  }
  if (!c.secure() && !c.trusted_key_files.empty()) {
    throw std::runtime_error(where + ": trusted_key_file needs secret_key_file (our key pair)");
  }
  if (!c.bind && c.secure() && c.trusted_key_files.size() != 1) {
    throw std::runtime_error(where +
                             ": a connecting stream trusts exactly one key (the server's), " +
                             std::to_string(c.trusted_key_files.size()) + " given");
  }
  if (tcp && !c.secure() && !c.insecure) {
    throw std::runtime_error(where + ": tcp endpoint without keys; give secret_key_file and " +
                             "trusted_key_file (see `driftflow keygen`), or insecure: true");
  }
  return c;
}

}  // namespace driftflow::net
