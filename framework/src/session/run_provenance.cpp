#include "session/run_provenance.hpp"

#include <google/protobuf/text_format.h>
#include <unistd.h>

#include <chrono>
#include <system_error>

#include "driftflow/abi.hpp"
#include "net/stream_binding.hpp"
#include "results/run_manifest.hpp"
#include "results/sha256.hpp"
#include "source_revision.hpp"  // generated at build time: DRIFTFLOW_SOURCE_REVISION

#ifndef DRIFTFLOW_SOURCE_REVISION
#define DRIFTFLOW_SOURCE_REVISION "unknown"
#endif
#ifndef DRIFTFLOW_COMPILER
#define DRIFTFLOW_COMPILER "unknown"
#endif
#ifndef DRIFTFLOW_BUILD_TYPE
#define DRIFTFLOW_BUILD_TYPE "unknown"
#endif

namespace driftflow {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string host_name() {
  char buffer[256] = {};
  if (::gethostname(buffer, sizeof buffer - 1) != 0) return "unknown";
  return buffer;
}

std::string file_time_utc(const fs::path& file) {
  std::error_code ec;
  const auto written = fs::last_write_time(file, ec);
  if (ec) return "";
  const auto system = std::chrono::file_clock::to_sys(written);
  return results::utc_iso8601(
      std::chrono::time_point_cast<std::chrono::system_clock::duration>(system));
}

// A file as the run found it: absolute path, bytes, modification time, SHA-256.
json file_identity(const fs::path& path) {
  json j = {{"path", fs::absolute(path).lexically_normal().string()}};
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (!ec && fs::exists(status) && !fs::is_regular_file(status)) {
    // A serial port, FIFO or socket: a live stream has no content to hash.
    j["kind"] = fs::is_character_file(status) ? "character device" : "not a regular file";
    return j;
  }
  const auto bytes = fs::file_size(path, ec);
  if (ec) {
    j["error"] = ec.message();
    return j;
  }
  j["bytes"] = bytes;
  j["modified_utc"] = file_time_utc(path);
  try {
    j["sha256"] = results::sha256_of_file(path);
  } catch (const std::exception& e) {
    j["error"] = e.what();
  }
  return j;
}

json graph_block(const ResolvedGraph& graph, const std::vector<std::string>& overrides) {
  std::string resolved;
  google::protobuf::TextFormat::PrintToString(graph.config, &resolved);
  // A graph a program built or gave as text (the Python package) has no
  // file to hash: its resolved text is what ran.
  json j = graph.from_file ? file_identity(graph.file)
                           : json{{"path", graph.file},
                                  {"kind", "graph given by the program, not a file"},
                                  {"resolved_text_sha256", results::sha256_of_text(resolved)}};
  j["name"] = graph.name;
  j["overrides"] = overrides;
  j["resolved_text"] = resolved;
  return j;
}

json nodes_block(const ResolvedGraph& graph) {
  json nodes = json::array();
  for (const auto& node : graph.nodes) {
    const auto& info = node.plugin->info();
    nodes.push_back({{"name", node.name},
                     {"plugin", info.name},
                     {"version", info.version},
                     {"library", fs::absolute(node.plugin->file()).lexically_normal().string()},
                     {"abi", kAbiVersion},
                     {"params", node.params}});
  }
  return nodes;
}

// Every file a node reads, by the parameters that declare it (ParamSpec::file).
json inputs_block(const ResolvedGraph& graph) {
  json inputs = json::array();
  for (const auto& node : graph.nodes) {
    for (const auto& spec : node.plugin->info().params) {
      if (spec.file != FileUse::kReads) continue;
      const auto given = node.params.find(spec.name);
      const std::string value = given != node.params.end() ? given->second : spec.default_value;
      if (value.empty()) continue;
      json j = file_identity(value);
      j["node"] = node.name;
      j["param"] = spec.name;
      inputs.push_back(std::move(j));
    }
  }
  return inputs;
}

json network_block(const ResolvedGraph& graph) {
  json streams = json::array();
  for (const auto& [name, stream] : graph.streams) {
    if (!stream.network_binding) continue;
    const bool sent = stream.producer.has_value();
    try {
      const auto config =
          net::resolve_binding(graph.config.network(*stream.network_binding), sent, graph.name);
      streams.push_back({{"stream", name},
                         {"direction", sent ? "sent" : "received"},
                         {"endpoint", config.endpoint},
                         {"bind", config.bind},
                         {"peer_id", config.peer_id}});
    } catch (const std::exception& e) {
      streams.push_back({{"stream", name}, {"error", e.what()}});
    }
  }
  return streams;
}

}  // namespace

json run_provenance(const ResolvedGraph& graph, const std::vector<std::string>& overrides) {
  return {{"driftflow",
           {{"version", DRIFTFLOW_VERSION_TEXT},
            {"source_revision", DRIFTFLOW_SOURCE_REVISION},
            {"compiler", DRIFTFLOW_COMPILER},
            {"build_type", DRIFTFLOW_BUILD_TYPE},
            {"abi", kAbiVersion}}},
          {"host", host_name()},
          {"graph", graph_block(graph, overrides)},
          {"nodes", nodes_block(graph)},
          {"inputs", inputs_block(graph)},
          {"network", network_block(graph)}};
}

}  // namespace driftflow
