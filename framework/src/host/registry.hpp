#pragma once
// Finds, loads and checks plugin libraries. Search order: --plugin-path
// folders, then DRIFTFLOW_PLUGIN_PATH (colon-separated), then the build
// tree's plugin folder, then the install prefix. The first library that
// declares a name wins; later ones with the same name are reported.
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "driftflow/plugin.hpp"

namespace boost::dll {
class shared_library;
}

namespace driftflow {

struct RegistryError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A node together with the library its code lives in. Members are destroyed
// in reverse order: the node first, then (possibly) the library, so a node
// can never outlive its code, whatever happens to the registry.
struct NodeInstance {
  std::shared_ptr<boost::dll::shared_library> library;
  std::unique_ptr<Node> node;
  NodeInstance() = default;
  NodeInstance(NodeInstance&&) noexcept = default;
  // Not defaulted: member-wise assignment would release the old library
  // before destroying the old node, running its destructor in unmapped code.
  NodeInstance& operator=(NodeInstance&& other) noexcept {
    if (this != &other) {
      node.reset();
      library = std::move(other.library);
      node = std::move(other.node);
    }
    return *this;
  }
  ~NodeInstance() { node.reset(); }
};

class LoadedPlugin {
 public:
  // Loads one library file; throws RegistryError naming the file when it is
  // not a driftflow plugin, was built for another ABI, or lacks an export.
  static std::shared_ptr<const LoadedPlugin> load(const std::filesystem::path& file);

  const PluginInfo& info() const { return info_; }
  const std::filesystem::path& file() const { return file_; }
  NodeInstance create(const Params& params) const;

 private:
  std::shared_ptr<boost::dll::shared_library> library_;
  std::filesystem::path file_;
  PluginInfo info_;
  CreateFn* create_ = nullptr;
};

class Registry {
 public:
  // `extra_dirs` come first in the search order (from --plugin-path).
  explicit Registry(std::vector<std::filesystem::path> extra_dirs = {});

  const std::vector<std::filesystem::path>& search_path() const { return search_path_; }
  // nullptr when no plugin of that name was found.
  std::shared_ptr<const LoadedPlugin> find(const std::string& name) const;
  std::vector<std::shared_ptr<const LoadedPlugin>> all() const;
  // Names within a small edit distance, best first (for "did you mean").
  std::vector<std::string> close_names(const std::string& name) const;
  // Libraries that could not be used, one line each (file: reason).
  const std::vector<std::string>& problems() const { return problems_; }

 private:
  void scan(const std::filesystem::path& dir);
  std::vector<std::filesystem::path> search_path_;
  std::map<std::string, std::shared_ptr<const LoadedPlugin>> plugins_;
  std::vector<std::string> problems_;
};

}  // namespace driftflow
