#include "graph/file_uses.hpp"

#include <map>
#include <optional>

#include "driftflow/params.hpp"
#include "host/registry.hpp"

namespace driftflow {
namespace {

struct FileUseAt {
  std::string node;
  std::string param;  // "parameter 'path'", or FileWritten::because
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
  const auto normal = path.lexically_normal();
  if (normal == "." || normal == ".." || !normal.has_filename()) {
    return std::string("names a folder, not a file: give a file name");
  }
  if (path.is_absolute()) return std::nullopt;  // written in place, outside the run's folder
  if (*normal.begin() == "..") {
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
  // One pass resolves every file the nodes read or write; the writes are
  // then checked against each other (as they come) and against the reads
  // (all known).
  struct Write {
    std::filesystem::path path;
    const ResolvedNode* node;
    std::string because;
    bool named_by_parameter;
  };
  std::map<std::filesystem::path, FileUseAt> reads, written;
  std::vector<Write> writes;
  std::vector<std::string> problems;
  const auto cwd = std::filesystem::current_path();
  // `because` is "parameter 'NAME'" or a FileWritten's; the messages say
  // "node 'a': parameter 'p' writes F" and "node 'a' writes F (because)".
  auto add_write = [&](const ResolvedNode& node, const std::string& value,
                       const std::string& because, bool named_by_parameter) {
    const std::string who = node.where.prefix() + "node '" + node.name + "'";
    if (const auto problem = unpublishable(value)) {
      problems.push_back(named_by_parameter
                             ? who + ": " + because + " (" + value + ") " + *problem
                             : who + ": " + value + " (" + because + ") " + *problem);
      return;
    }
    const auto path = resolved(output_dir, value);
    writes.push_back({path, &node, because, named_by_parameter});
    const auto [earlier, inserted] = written.emplace(path, FileUseAt{node.name, because});
    if (!inserted) {
      const std::string what = named_by_parameter
                                   ? who + ": " + because + " writes " + path.string()
                                   : who + " writes " + path.string() + " (" + because + ")";
      problems.push_back(what + ", which node '" + earlier->second.node + "' (" +
                         earlier->second.param +
                         ") writes too: give one of them another file name");
    }
  };
  for (const auto& node : graph.nodes) {
    const PluginInfo& info = node.plugin->info();
    for (const auto& spec : info.params) {
      if (spec.file == FileUse::kNone) continue;
      const std::string value = value_of(node, spec);
      if (value.empty()) continue;
      if (spec.file == FileUse::kReads) {
        reads.emplace(resolved(cwd, value), FileUseAt{node.name, "parameter '" + spec.name + "'"});
        continue;
      }
      add_write(node, value, "parameter '" + spec.name + "'", true);
    }
    if (info.files_written == nullptr) continue;
    std::vector<FileWritten> more;
    try {
      more = info.files_written(Params(node.name, info.params, node.params));
    } catch (const std::exception&) {
      continue;  // parameters the validation has refused already
    }
    for (const auto& file : more) add_write(node, file.path, file.because, false);
  }
  for (const auto& write : writes) {
    const auto read = reads.find(write.path);
    if (read == reads.end()) continue;
    const std::string who = write.node->where.prefix() + "node '" + write.node->name + "'";
    problems.push_back(
        (write.named_by_parameter
             ? who + ": " + write.because + " would write " + read->first.string()
             : who + " would write " + read->first.string() + " (" + write.because + ")") +
        ", the file node '" + read->second.node + "' reads (" + read->second.param +
        "): the record would be replaced by a result");
  }
  return problems;
}

}  // namespace driftflow
