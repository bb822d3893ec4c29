// driftflow verify DIR: whether a published run still matches what it was
// made from and what it wrote. Recomputes the SHA-256 of every input file
// its run.json lists (the records the sources read, the graph file) and of
// every result file; prints one line per file and exits 0 only when all
// match.
#include <filesystem>
#include <iostream>

#include "cli/graph_session.hpp"
#include "cli/verb.hpp"
#include "results/run_manifest.hpp"
#include "results/sha256.hpp"

namespace driftflow::cli {
namespace {

using nlohmann::json;

// "" when the file is as `recorded` says, otherwise what differs.
std::string input_difference(const json& recorded) {
  const std::filesystem::path path = recorded.value("path", "");
  if (recorded.contains("kind")) return "";  // a device or a pipe: a live stream, never hashed
  if (!recorded.contains("sha256")) {
    return "the run could not read it (" + recorded.value("error", std::string("no hash")) + ")";
  }
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  if (ec) return "missing (" + ec.message() + ")";
  if (bytes != recorded.value("bytes", std::uint64_t{0})) {
    return std::to_string(bytes) + " bytes now, " +
           std::to_string(recorded.value("bytes", std::uint64_t{0})) + " when the run read it";
  }
  if (results::sha256_of_file(path) != recorded.value("sha256", "")) {
    return "its SHA-256 differs from when the run read it";
  }
  return "";
}

int verify_verb(const std::vector<std::string>& args) {
  namespace po = boost::program_options;
  std::string dir;
  po::options_description description("verify options");
  description.add_options()("dir", po::value(&dir)->required(), "output folder of a run");
  po::positional_options_description positional;
  positional.add("dir", 1);
  po::variables_map vm;
  if (auto code = parse_verb_args(args, "driftflow verify DIR", description, positional, vm)) {
    return *code;
  }
  std::optional<results::RunManifest> manifest;
  try {
    manifest = results::read_manifest(dir);
  } catch (const std::exception& e) {
    std::cerr << "driftflow verify: " << e.what() << '\n';
    return kExitFailure;
  }
  if (!manifest) {
    std::cerr << "driftflow verify: " << dir << ": no run.json (not the output folder of a "
              << "driftflow run, or its publishing was cut short)\n";
    return kExitUsage;
  }
  std::cout << "run " << manifest->id << " of graph '" << manifest->graph << "' ("
            << manifest->status << ")\n";
  int changed = 0;
  json inputs = manifest->provenance.value("inputs", json::array());
  if (manifest->provenance.contains("graph")) inputs.push_back(manifest->provenance["graph"]);
  for (const auto& input : inputs) {
    const std::string difference = input_difference(input);
    const bool live = input.contains("kind");
    std::cout << (!difference.empty() ? "CHANGED  input  "
                  : live              ? "live     input  "
                                      : "ok       input  ")
              << input.value("path", std::string())
              << (live ? " (" + input.value("kind", std::string()) + ", not hashed)" : "")
              << (difference.empty() ? "" : ": ") << difference << '\n';
    changed += difference.empty() ? 0 : 1;
  }
  const auto mismatches = results::manifest_mismatches(dir, *manifest);
  for (const auto& line : mismatches) std::cout << "CHANGED  result " << line << '\n';
  changed += static_cast<int>(mismatches.size());
  if (mismatches.empty()) {
    std::cout << "ok       results: the " << manifest->files.size() << " files the run published\n";
  }
  if (changed > 0) {
    std::cerr << "driftflow verify: " << changed << " file" << (changed == 1 ? "" : "s")
              << " no longer as run " << manifest->id << " had " << (changed == 1 ? "it" : "them")
              << '\n';
    return kExitFailure;
  }
  return kExitOk;
}

const RegisterVerb registered{
    {"verify", "check a run's inputs and results against the SHA-256 in its run.json",
     verify_verb}};

}  // namespace
}  // namespace driftflow::cli
