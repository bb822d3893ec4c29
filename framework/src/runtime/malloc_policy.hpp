#pragma once
// How a running graph asks the C library's allocator to treat the buffers
// it frees. ZeroMQ allocates every received message on its I/O thread and
// the graph frees it on another, once per batch; with glibc's defaults the
// freed top of that thread's heap is handed back to the kernel (trimmed)
// almost every time and faulted in again for the next message, which cost
// more than the transfer itself (docs/network.md, "Where the time went").
// Keeping freed memory for reuse removes that; the price is that up to
// kTrimThreshold of free memory per heap stays with the process.
#include <cstddef>

namespace driftflow {

inline constexpr std::size_t kTrimThreshold = std::size_t{64} << 20;

// Sets the policy once per process (later calls do nothing). Only where
// the C library is glibc; elsewhere a no-op.
void keep_freed_memory_for_reuse();

}  // namespace driftflow
