#include "host/registry.hpp"

#include <algorithm>
#include <boost/dll/shared_library.hpp>
#include <cstdlib>
#include <sstream>

#include "api/plugin_dirs.hpp"
#include "host/close_matches.hpp"

namespace driftflow {
namespace fs = std::filesystem;

std::shared_ptr<const LoadedPlugin> LoadedPlugin::load(const fs::path& file) {
  auto plugin = std::make_shared<LoadedPlugin>();
  plugin->file_ = file;
  try {
    plugin->library_ = std::make_shared<boost::dll::shared_library>(
        boost::dll::fs::path(file.string()), boost::dll::load_mode::rtld_local);
  } catch (const std::exception& e) {
    throw RegistryError(file.string() + ": cannot load library: " + e.what());
  }
  auto& lib = *plugin->library_;
  // The ABI number is read before anything else: a library built against
  // other headers may have different layouts for every other export.
  if (!lib.has("driftflow_abi_version")) {
    throw RegistryError(file.string() +
                        ": not a driftflow plugin (no driftflow_abi_version symbol)");
  }
  const std::uint32_t abi = lib.get<const std::uint32_t>("driftflow_abi_version");
  if (abi != kAbiVersion) {
    throw RegistryError(file.string() + ": plugin ABI version " + std::to_string(abi) +
                        ", this driftflow expects " + std::to_string(kAbiVersion) +
                        " (rebuild the plugin against this driftflow)");
  }
  for (const char* symbol : {"driftflow_describe", "driftflow_create"}) {
    if (!lib.has(symbol)) {
      throw RegistryError(file.string() + ": missing export " + symbol +
                          " (declare the plugin with DRIFTFLOW_PLUGIN)");
    }
  }
  try {
    plugin->info_ = lib.get_alias<DescribeFn>("driftflow_describe")();
  } catch (const std::exception& e) {
    throw RegistryError(file.string() + ": describe() failed: " + e.what());
  }
  if (plugin->info_.name.empty()) throw RegistryError(file.string() + ": plugin has no name");
  // The engine reaches ports by index: the handles must agree with the list.
  if (const auto problem = port_problem(plugin->info_); !problem.empty()) {
    throw RegistryError(file.string() + ": plugin " + plugin->info_.name + ": " + problem);
  }
  plugin->create_ = &lib.get_alias<CreateFn>("driftflow_create");
  return plugin;
}

NodeInstance LoadedPlugin::create(const Params& params) const {
  NodeInstance instance;
  instance.library = library_;
  instance.node = create_(params);
  if (!instance.node) throw std::runtime_error("plugin " + info_.name + " created no node");
  return instance;
}

Registry::Registry(std::vector<fs::path> extra_dirs) : search_path_(std::move(extra_dirs)) {
  if (const char* env = std::getenv("DRIFTFLOW_PLUGIN_PATH"); env != nullptr) {
    std::stringstream dirs(env);
    std::string dir;
    while (std::getline(dirs, dir, ':')) {
      if (!dir.empty()) search_path_.emplace_back(dir);
    }
  }
  search_path_.push_back(bundled_plugin_dir());
  for (const auto& dir : search_path_) scan(dir);
}

void Registry::scan(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.is_regular_file() && entry.path().extension() == ".so") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& file : files) {
    try {
      auto plugin = LoadedPlugin::load(file);
      const auto& name = plugin->info().name;
      if (auto it = plugins_.find(name); it != plugins_.end()) {
        if (fs::equivalent(it->second->file(), file, ec)) continue;
        problems_.push_back(file.string() + ": plugin '" + name + "' already loaded from " +
                            it->second->file().string() + " (ignored)");
        continue;
      }
      plugins_.emplace(name, std::move(plugin));
    } catch (const RegistryError& e) {
      problems_.emplace_back(e.what());
    }
  }
}

std::shared_ptr<const LoadedPlugin> Registry::find(const std::string& name) const {
  auto it = plugins_.find(name);
  return it == plugins_.end() ? nullptr : it->second;
}

std::vector<std::shared_ptr<const LoadedPlugin>> Registry::all() const {
  std::vector<std::shared_ptr<const LoadedPlugin>> out;
  for (const auto& [name, plugin] : plugins_) out.push_back(plugin);
  return out;
}

std::vector<std::string> Registry::close_names(const std::string& name) const {
  std::vector<std::string> names;
  for (const auto& entry : plugins_) names.push_back(entry.first);
  return close_matches(name, names);
}

}  // namespace driftflow
