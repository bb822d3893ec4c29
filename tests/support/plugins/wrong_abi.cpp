// Test library: claims an ABI version this driftflow does not speak.
#include <boost/config.hpp>
#include <cstdint>

extern "C" BOOST_SYMBOL_EXPORT const std::uint32_t driftflow_abi_version;
const std::uint32_t driftflow_abi_version = 999;
