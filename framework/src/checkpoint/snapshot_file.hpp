#pragma once
// A committed checkpoint on disk (docs/checkpoint.md): every node's state
// at one aligned marker, with what it belongs to (the graph's SHA-256, the
// run whose staging folder holds the sinks' committed output). One file,
// DIR/checkpoint, replaced whole by write-to-temp + fsync + rename, so a
// process killed at any moment leaves either the previous checkpoint or the
// next one, never a mix; a SHA-256 of the contents catches a damaged file.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace driftflow::checkpoint {

struct NodeState {
  std::string name;
  std::string plugin;
  std::string version;
  std::vector<std::byte> state;  // the engine's counters, then the node's own bytes
};

struct Snapshot {
  std::string graph_sha256;
  std::string run_id;
  std::uint64_t id = 0;   // markers are numbered from 1 through a run and its resumptions
  bool finished = false;  // the run ended and published: nothing to resume
  std::vector<NodeState> nodes;
};

inline constexpr const char* kFileName = "checkpoint";

// Throws std::runtime_error naming the file when it cannot be written.
void write_snapshot(const std::filesystem::path& dir, const Snapshot& snapshot);
// nullopt when DIR holds no checkpoint; throws std::runtime_error naming
// the file when it is damaged or of another format.
std::optional<Snapshot> read_snapshot(const std::filesystem::path& dir);

}  // namespace driftflow::checkpoint
