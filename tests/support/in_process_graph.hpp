#pragma once
// A graph given as text, resolved and run in this process with the test
// plugins (tests/support/plugins) ahead of the build's own.
#include <filesystem>
#include <string>

#include "engine/engine.hpp"
#include "graph/graph_model.hpp"
#include "host/registry.hpp"

namespace driftflow::testing {

// The registry with the test plugins first.
Registry test_registry();

// Parses, validates and runs with `out_dir` as output folder and the log
// silenced; GraphError propagates.
RunResult run_text(const std::string& graph_text, const std::filesystem::path& out_dir);

}  // namespace driftflow::testing
