#include "graph/file_uses.hpp"

#include <map>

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

}  // namespace

std::vector<std::string> file_use_conflicts(const ResolvedGraph& graph,
                                            const std::filesystem::path& output_dir) {
  std::map<std::filesystem::path, FileUseAt> reads, writes;
  std::vector<std::string> problems;
  const auto cwd = std::filesystem::current_path();
  for (const auto& node : graph.nodes) {
    for (const auto& spec : node.plugin->info().params) {
      if (spec.file == FileUse::kNone) continue;
      const std::string value = value_of(node, spec);
      if (value.empty()) continue;
      const FileUseAt use{node.name, spec.name};
      if (spec.file == FileUse::kReads) {
        reads.emplace(resolved(cwd, value), use);
        continue;
      }
      const auto path = resolved(output_dir, value);
      const auto [earlier, inserted] = writes.emplace(path, use);
      if (!inserted) {
        problems.push_back(node.where.prefix() + "node '" + node.name + "': parameter '" +
                           spec.name + "' writes " + path.string() + ", which node '" +
                           earlier->second.node + "' (parameter '" + earlier->second.param +
                           "') writes too: give one of them another file name");
      }
    }
  }
  for (const auto& node : graph.nodes) {
    for (const auto& spec : node.plugin->info().params) {
      if (spec.file != FileUse::kWrites) continue;
      const std::string value = value_of(node, spec);
      if (value.empty()) continue;
      const auto read = reads.find(resolved(output_dir, value));
      if (read == reads.end()) continue;
      problems.push_back(node.where.prefix() + "node '" + node.name + "': parameter '" + spec.name +
                         "' would write " + read->first.string() + ", the file node '" +
                         read->second.node + "' reads (parameter '" + read->second.param +
                         "'): the record would be replaced by a result");
    }
  }
  return problems;
}

}  // namespace driftflow
