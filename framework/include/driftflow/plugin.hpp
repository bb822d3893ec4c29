#pragma once
// Everything a plugin author includes. A plugin is a shared library with one
// PluginInfo and one factory, exported with DRIFTFLOW_PLUGIN:
//
//   class Gain : public driftflow::Node { ... };
//   driftflow::PluginInfo describe() { ... }
//   DRIFTFLOW_PLUGIN(describe, [](const driftflow::Params& p) {
//     return std::make_unique<Gain>(p);
//   })
#include <boost/dll/alias.hpp>
#include <functional>
#include <memory>
#include <string>

#include "driftflow/abi.hpp"
#include "driftflow/description.hpp"
#include "driftflow/node.hpp"
#include "driftflow/params.hpp"

namespace driftflow {

using DescribeFn = PluginInfo();
using CreateFn = std::unique_ptr<Node>(const Params&);

// PluginInfo::check_params for a node whose constructor reads and
// cross-checks its parameters and touches nothing else (no file, no
// device, no thread): constructing one is the joint check, so validation
// refuses what creating the node would.
//   info.check_params = driftflow::check_by_constructing<Gain>;
template <class NodeType>
std::string check_by_constructing(const Params& params) {
  [[maybe_unused]] const NodeType node(params);
  return {};
}

}  // namespace driftflow

// Exports, under fixed names the registry looks up:
//   driftflow_abi_version   (a std::uint32_t, checked first)
//   driftflow_describe      (PluginInfo())
//   driftflow_create        (std::unique_ptr<Node>(const Params&))
#define DRIFTFLOW_PLUGIN(describe_fn, create_fn)                                         \
  extern "C" BOOST_SYMBOL_EXPORT const std::uint32_t driftflow_abi_version;              \
  const std::uint32_t driftflow_abi_version = DRIFTFLOW_ABI_VERSION;                     \
  namespace driftflow_plugin_export {                                                    \
  inline ::driftflow::PluginInfo describe_entry() { return describe_fn(); }              \
  inline std::unique_ptr<::driftflow::Node> create_entry(const ::driftflow::Params& p) { \
    return (create_fn)(p);                                                               \
  }                                                                                      \
  }                                                                                      \
  BOOST_DLL_ALIAS(driftflow_plugin_export::describe_entry, driftflow_describe)           \
  BOOST_DLL_ALIAS(driftflow_plugin_export::create_entry, driftflow_create)
