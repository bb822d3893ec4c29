#include "results/run_manifest.hpp"

#include <ctime>
#include <fstream>
#include <stdexcept>

#include "results/sha256.hpp"

namespace driftflow::results {

using nlohmann::json;

namespace {
constexpr const char* kCoreFields[] = {"run_id",    "graph_name",  "status",
                                       "exit_code", "started_utc", "ended_utc",
                                       "files",     "partial",     "error"};

// What report and verify read of the provenance: a file's identity
// ({path, bytes, sha256} or {path, error}) for the graph and each input,
// the build's strings. A run.json edited by hand is refused here, naming
// the field, instead of failing inside the JSON library.
void check_provenance(const json& p, const std::string& where) {
  auto wrong = [&](const std::string& field) {
    return std::runtime_error(where + ": field '" + field + "' has the wrong type");
  };
  auto check_identity = [&](const json& f, const std::string& field) {
    if (!f.is_object()) throw wrong(field);
    for (const char* key : {"path", "sha256", "error"}) {
      if (f.contains(key) && !f.at(key).is_string()) throw wrong(field + "." + key);
    }
    if (f.contains("bytes") && !f.at("bytes").is_number_unsigned()) throw wrong(field + ".bytes");
  };
  if (p.contains("graph")) check_identity(p.at("graph"), "graph");
  if (p.contains("inputs")) {
    if (!p.at("inputs").is_array()) throw wrong("inputs");
    for (std::size_t i = 0; i < p.at("inputs").size(); ++i) {
      check_identity(p.at("inputs")[i], "inputs[" + std::to_string(i) + "]");
    }
  }
  if (p.contains("host") && !p.at("host").is_string()) throw wrong("host");
  if (p.contains("driftflow")) {
    const json& d = p.at("driftflow");
    if (!d.is_object()) throw wrong("driftflow");
    for (const char* key : {"version", "source_revision", "compiler", "build_type"}) {
      if (d.contains(key) && !d.at(key).is_string()) throw wrong("driftflow." + std::string(key));
    }
  }
}

}  // namespace

json to_json(const RunManifest& m) {
  json files = json::array();
  for (const auto& f : m.files) {
    files.push_back({{"path", f.path}, {"bytes", f.bytes}, {"sha256", f.sha256}});
  }
  json j = m.provenance.is_object() ? m.provenance : json::object();
  for (const char* key : kCoreFields) j.erase(key);
  j.update({{"run_id", m.id},
            {"graph_name", m.graph},
            {"status", m.status},
            {"exit_code", m.exit_code},
            {"started_utc", m.started_utc},
            {"ended_utc", m.ended_utc},
            {"files", files}});
  if (!m.partial.empty()) j["partial"] = m.partial;
  if (!m.error.empty()) j["error"] = m.error;
  return j;
}

RunManifest manifest_from_json(const json& j, const std::string& where) {
  auto field = [&](const json& object, const char* key, auto fallback) {
    using T = decltype(fallback);
    try {
      return object.contains(key) ? object.at(key).get<T>() : fallback;
    } catch (const json::exception&) {
      throw std::runtime_error(where + ": field '" + key + "' has the wrong type");
    }
  };
  if (!j.is_object() || !j.contains("run_id") || !j.contains("files") ||
      !j.at("files").is_array()) {
    throw std::runtime_error(where + ": not a run manifest (no run_id or files)");
  }
  RunManifest m;
  m.id = field(j, "run_id", std::string());
  m.graph = field(j, "graph_name", std::string());
  m.status = field(j, "status", std::string());
  m.exit_code = field(j, "exit_code", 0);
  m.error = field(j, "error", std::string());
  m.partial = field(j, "partial", std::vector<std::string>());
  m.started_utc = field(j, "started_utc", std::string());
  m.ended_utc = field(j, "ended_utc", std::string());
  for (const auto& f : j.at("files")) {
    if (!f.is_object()) throw std::runtime_error(where + ": an entry of 'files' is no object");
    ManifestFile file{field(f, "path", std::string()), field(f, "bytes", std::uint64_t{0}),
                      field(f, "sha256", std::string())};
    const std::filesystem::path path(file.path);
    // A manifest names files inside its folder only: never absolute, never "..".
    const auto normal = path.lexically_normal();
    if (file.path.empty() || path.is_absolute() || normal.empty() || *normal.begin() == "..") {
      throw std::runtime_error(where + ": file entry '" + file.path +
                               "' is not a path inside the folder");
    }
    m.files.push_back(std::move(file));
  }
  m.provenance = j;
  for (const char* key : kCoreFields) m.provenance.erase(key);
  check_provenance(m.provenance, where);
  return m;
}

std::optional<RunManifest> read_manifest(const std::filesystem::path& dir) {
  const auto path = dir / kManifestName;
  std::ifstream in(path);
  if (!in) {
    if (!std::filesystem::exists(path)) return std::nullopt;
    throw std::runtime_error(path.string() + ": cannot be read");
  }
  try {
    return manifest_from_json(json::parse(in), path.string());
  } catch (const json::exception& e) {
    throw std::runtime_error(path.string() + ": not valid JSON: " + e.what());
  }
}

std::vector<std::string> manifest_mismatches(const std::filesystem::path& dir,
                                             const RunManifest& manifest) {
  std::vector<std::string> problems;
  for (const auto& f : manifest.files) {
    const auto path = dir / f.path;
    std::error_code ec;
    const auto bytes = std::filesystem::file_size(path, ec);
    if (ec) {
      problems.push_back(path.string() + ": listed in run.json (run " + manifest.id +
                         ") but missing");
    } else if (bytes != f.bytes) {
      problems.push_back(path.string() + ": " + std::to_string(bytes) + " bytes, but run " +
                         manifest.id + " published " + std::to_string(f.bytes) +
                         ": the file changed after the run");
    } else if (sha256_of_file(path) != f.sha256) {
      problems.push_back(path.string() + ": its SHA-256 differs from what run " + manifest.id +
                         " published: the file changed after the run");
    }
  }
  return problems;
}

std::string utc_iso8601(std::chrono::system_clock::time_point when) {
  const std::time_t t = std::chrono::system_clock::to_time_t(when);
  std::tm utc{};
  gmtime_r(&t, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

}  // namespace driftflow::results
