#include "api/plugin_dirs.hpp"

#include <boost/dll/runtime_symbol_info.hpp>

namespace driftflow {

std::filesystem::path bundled_plugin_dir() {
  const std::filesystem::path self(boost::dll::this_line_location().string());
  const auto build_tree = self.parent_path().parent_path();
  std::error_code ec;
  if (std::filesystem::exists(build_tree / "CMakeCache.txt", ec)) return build_tree / "plugins";
  return self.parent_path() / "driftflow" / "plugins";
}

}  // namespace driftflow
