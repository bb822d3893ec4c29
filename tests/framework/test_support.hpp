#pragma once
// Helpers shared by the framework tests: scratch folders, running a graph
// given as text, reading csv_sink output, running the CLI.
#include <filesystem>
#include <string>
#include <vector>

#include "engine/engine.hpp"
#include "graph/graph_model.hpp"
#include "host/registry.hpp"

namespace driftflow::testing {

// A fresh empty folder under the system temp dir, unique per test.
std::filesystem::path scratch_dir(const std::string& name);

// The registry with the test plugins first.
Registry test_registry();

// Parses, validates and runs; GraphError propagates.
RunResult run_text(const std::string& graph_text, const std::filesystem::path& out_dir);

// The value columns (after index, time_s) of a csv_sink file, row by row.
std::vector<std::vector<double>> read_sink_csv(const std::filesystem::path& file);

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout and stderr, interleaved
};
// Runs a shell command line; exit code as the shell reports it.
CommandResult run_command(const std::string& command);

// The driftflow CLI with the test plugin folder on its path.
std::string cli();

void write_file(const std::filesystem::path& path, const std::string& content);

}  // namespace driftflow::testing
