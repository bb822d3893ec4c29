#pragma once
// The ABI contract between the host and a plugin library. The registry reads
// `driftflow_abi_version` before touching anything else in a library and
// refuses a library whose number differs: any change to a type that crosses
// the boundary (PluginInfo, Node, Context, Params, Batch, the messages) bumps it.
// Version 2: typed ports, span batches from engine pools, role from ports.
#include <cstdint>

#define DRIFTFLOW_ABI_VERSION 2u

namespace driftflow {
inline constexpr std::uint32_t kAbiVersion = DRIFTFLOW_ABI_VERSION;
}  // namespace driftflow
