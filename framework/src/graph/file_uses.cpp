#include "graph/file_uses.hpp"

#include <map>
#include <optional>

#include "host/registry.hpp"

namespace driftflow {
namespace {

struct FileUseAt {
  std::string node;
  std::string param;
};

// The parameter's value as the node gets it: given, or its default.
std::string value_of(const ResolvedNode& node, const ParamSpec& spec) {
  const auto given = node.params.find(spec.name);
  return given != node.params.end() ? given->second : spec.default_value;
}

std::filesystem::path resolved(const std::filesystem::path& base, const std::string& value) {
  const std::filesystem::path path(value);
  const std::filesystem::path full = path.is_absolute() ? path : base / path;
  std::error_code ec;
  const auto canonical = std::filesystem::weakly_canonical(std::filesystem::absolute(full), ec);
  return ec ? full.lexically_normal() : canonical;
}

// A run's files are staged in a folder inside the output folder and
// published from there as a whole (results/run_folder.hpp): a relative name
// must stay inside it and keep clear of the names publishing uses.
std::optional<std::string> unpublishable(const std::string& value) {
  const std::filesystem::path path(value);
  if (path.is_absolute()) return std::nullopt;  // written in place, outside the run's folder
  const auto normal = path.lexically_normal();
  if (normal.empty() || *normal.begin() == "..") {
    return std::string(
        "leads out of the output folder; a run's results are published from it "
        "as a whole: give a name inside it, or an absolute path");
  }
  const std::string first = normal.begin()->string();
  if (first == "run.json" || first == "failed-run" || first == "network.json" ||
      first.rfind(".staging-", 0) == 0 || first.rfind(".run.json.", 0) == 0 ||
      first == ".publish.lock") {
    return "is a name driftflow keeps for the run's manifest (run.json, failed-run/, "
           "network.json, .staging-*, .run.json.*, .publish.lock): give another";
  }
  return std::nullopt;
}

}  // namespace

std::vector<std::string> file_use_conflicts(const ResolvedGraph& graph,
                                            const std::filesystem::path& output_dir) {
  // One pass resolves every file parameter; the writes are then checked
  // against each other (as they come) and against the reads (all known).
  struct Write {
    std::filesystem::path path;
    const ResolvedNode* node;
    std::string param;
  };
  std::map<std::filesystem::path, FileUseAt> reads, written;
  std::vector<Write> writes;
  std::vector<std::string> problems;
  const auto cwd = std::filesystem::current_path();
  for (const auto& node : graph.nodes) {
    for (const auto& spec : node.plugin->info().params) {
      if (spec.file == FileUse::kNone) continue;
      const std::string value = value_of(node, spec);
      if (value.empty()) continue;
      if (spec.file == FileUse::kReads) {
        reads.emplace(resolved(cwd, value), FileUseAt{node.name, spec.name});
        continue;
      }
      if (const auto problem = unpublishable(value)) {
        problems.push_back(node.where.prefix() + "node '" + node.name + "': parameter '" +
                           spec.name + "' (" + value + ") " + *problem);
        continue;
      }
      const auto path = resolved(output_dir, value);
      writes.push_back({path, &node, spec.name});
      const auto [earlier, inserted] = written.emplace(path, FileUseAt{node.name, spec.name});
      if (!inserted) {
        problems.push_back(node.where.prefix() + "node '" + node.name + "': parameter '" +
                           spec.name + "' writes " + path.string() + ", which node '" +
                           earlier->second.node + "' (parameter '" + earlier->second.param +
                           "') writes too: give one of them another file name");
      }
    }
  }
  for (const auto& write : writes) {
    const auto read = reads.find(write.path);
    if (read == reads.end()) continue;
    problems.push_back(write.node->where.prefix() + "node '" + write.node->name + "': parameter '" +
                       write.param + "' would write " + read->first.string() + ", the file node '" +
                       read->second.node + "' reads (parameter '" + read->second.param +
                       "'): the record would be replaced by a result");
  }
  return problems;
}

}  // namespace driftflow
