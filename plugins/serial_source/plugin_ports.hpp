#pragma once
// serial_source's port, shared by the description (plugin_params.cpp) and
// the node (plugin.cpp).
#include <driftflow/ports.hpp>

namespace serial {

inline constexpr driftflow::Output<driftflow::Samples> kOut{"out"};

}  // namespace serial
