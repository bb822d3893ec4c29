#pragma once
// Where the bundled plugins are, found from where libdriftflow itself was
// loaded, so neither the build tree nor the install carries an absolute
// path: in a build tree (<build>/framework/libdriftflow.so, a CMakeCache.txt
// in <build>) they are in <build>/plugins; installed, beside the library in
// <libdir>/driftflow/plugins.
#include <filesystem>

namespace driftflow {

std::filesystem::path bundled_plugin_dir();

}  // namespace driftflow
