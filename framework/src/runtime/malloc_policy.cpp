#include "runtime/malloc_policy.hpp"

#include <mutex>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace driftflow {

void keep_freed_memory_for_reuse() {
#if defined(__GLIBC__)
  static std::once_flag once;
  std::call_once(once, [] {
    // Setting the trim threshold fixes the mmap threshold too (glibc stops
    // adapting it), so set that as well: blocks below it come from the heap
    // and are reused, instead of being mapped and unmapped per message.
    mallopt(M_TRIM_THRESHOLD, static_cast<int>(kTrimThreshold));
    mallopt(M_TOP_PAD, 16 << 20);
    mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest on 64-bit
  });
#endif
}

}  // namespace driftflow
