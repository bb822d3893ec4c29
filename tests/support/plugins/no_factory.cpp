// Test library: right ABI version but no factory export.
#include <boost/config.hpp>
#include <driftflow/abi.hpp>

extern "C" BOOST_SYMBOL_EXPORT const std::uint32_t driftflow_abi_version;
const std::uint32_t driftflow_abi_version = DRIFTFLOW_ABI_VERSION;
