#pragma once
// Two graphs joined by a network stream, run in one process on two engines
// as two hosts would: the graph that binds starts first; once it logs its
// endpoint, "ENDPOINT" in the other graph's text is replaced by it and
// that graph runs.
#include <filesystem>
#include <string>

#include "engine/engine.hpp"

namespace benchnet {

struct LinkedRun {
  driftflow::RunResult bound;
  driftflow::RunResult connected;
  bool ok() const { return bound.exit_code == 0 && connected.exit_code == 0; }
  std::string error() const { return bound.error + " " + connected.error; }
};

LinkedRun run_linked(const std::string& bound_graph, const std::filesystem::path& bound_out,
                     const std::string& connected_graph,
                     const std::filesystem::path& connected_out);

}  // namespace benchnet
