#pragma once
// run.json: which files make up one published run, and how that run ended.
// Written last when a run is published, so a folder with result files and
// no run.json is one whose publishing was cut short (or that no run of
// driftflow wrote); `driftflow report` checks every listed file against
// its size and SHA-256 before it shows anything.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace driftflow::results {

inline constexpr const char* kManifestName = "run.json";
inline constexpr const char* kFailedRunFolder = "failed-run";

struct ManifestFile {
  std::string path;  // relative to the output folder, '/'-separated
  std::uint64_t bytes = 0;
  std::string sha256;
};

struct RunManifest {
  std::string id;      // "20261221T170102Z-4242": UTC start and process id
  std::string graph;   // the graph's name
  std::string status;  // "complete", "partial" (see `partial`) or "failed" (see `error`)
  int exit_code = 0;
  std::string error;
  std::vector<std::string> partial;
  std::string started_utc;  // ISO 8601
  std::string ended_utc;
  std::vector<ManifestFile> files;
  // Where the results come from (cli/run_provenance.hpp): "driftflow",
  // "host", "graph", "nodes", "inputs", "network"; written beside the fields
  // above, read back as whatever run.json holds besides them.
  nlohmann::json provenance = nlohmann::json::object();
};

nlohmann::json to_json(const RunManifest& manifest);
// Throws std::runtime_error naming `where` and the field when `j` is not a manifest.
RunManifest manifest_from_json(const nlohmann::json& j, const std::string& where);

// The manifest of `dir`, nullopt when it has none; throws std::runtime_error
// when run.json exists but cannot be read as one.
std::optional<RunManifest> read_manifest(const std::filesystem::path& dir);

// One line per listed file that is missing, or whose size or SHA-256 no
// longer matches: empty when the folder holds exactly what the run published.
std::vector<std::string> manifest_mismatches(const std::filesystem::path& dir,
                                             const RunManifest& manifest);

// "2026-12-21T17:01:02Z" for a time point of the system clock.
std::string utc_iso8601(std::chrono::system_clock::time_point when);

}  // namespace driftflow::results
