#pragma once
// A network binding of a graph (graph.proto StreamBinding) resolved to what
// the transport uses: defaults applied, ${VAR} references expanded, the
// combinations that cannot work refused. Graph validation uses this and
// nothing else of net/.
#include <cstdint>
#include <string>
#include <vector>

#include "driftflow/graph.pb.h"

namespace driftflow::net {

enum class Backpressure { kBlock, kDropOldest };

// A StreamBinding with defaults applied and ${VAR} references expanded.
struct StreamConfig {
  std::string stream;
  std::string endpoint;
  bool bind = false;  // otherwise connect
  Backpressure backpressure = Backpressure::kBlock;
  double replay_seconds = 60;
  std::uint64_t replay_bytes = 64ull << 20;
  std::uint32_t receivers = 1;
  std::uint32_t producers = 1;
  std::string state_file;
  std::string peer_id;
  std::string clock_domain = "steady";
  int heartbeat_ms = 1000;
  int drain_timeout_ms = 5000;
  std::string secret_key_file;
  std::vector<std::string> trusted_key_files;
  bool insecure = false;
  bool float32 = false;  // samples sent as float32 (sample_format FLOAT32, protocol 1.2)
  bool secure() const { return !secret_key_file.empty(); }
};

// `is_output`: the stream has a producer in this graph (we send). Throws
// std::runtime_error naming the stream and the field on a bad binding.
StreamConfig resolve_binding(const graph::StreamBinding& binding, bool is_output,
                             const std::string& graph_name);

// "${NAME}" and "${NAME:-default}" from the environment, so one graph file
// serves many hosts; an unset variable without default is an error.
std::string expand_environment(const std::string& text, const std::string& what);

}  // namespace driftflow::net
