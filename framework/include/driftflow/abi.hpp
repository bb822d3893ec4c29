#pragma once
// The ABI contract between the host and a plugin library. The registry reads
// `driftflow_abi_version` before touching anything else in a library and
// refuses a library whose number differs: any change to a type that crosses
// the boundary (PluginInfo, Node, Context, Params, Batch, the messages) bumps it.
// Version 2: typed ports, span batches from engine pools, role from ports.
// Version 3: an output port says whether it may carry non-finite values;
// a plugin may check its parameters jointly (PluginInfo::check_params) and
// say which parameters name files it reads or writes (ParamSpec::file).
// Version 4: a node may say that its results cover less than its input
// (Context::mark_partial), so a run stopped early is published as partial.
// Version 5: ports declare units (the classes an input accepts, where an
// output's unit comes from), so validation refuses a unit mismatch.
// Version 6: checkpoints: Node::save(StateWriter&, Context&) and
// restore(StateReader&, Context&) (driftflow/state.hpp).
// Version 7: a plugin may list the files it writes that no parameter names
// as given (PluginInfo::files_written), so validation checks them too.
#include <cstdint>

#define DRIFTFLOW_ABI_VERSION 7u

namespace driftflow {
inline constexpr std::uint32_t kAbiVersion = DRIFTFLOW_ABI_VERSION;
}  // namespace driftflow
