#include "erfinv_stage/core/heap_retention.hpp"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace erfinv_stage {

bool retain_freed_heap_memory() {
#if defined(__GLIBC__)
  // A fixed M_MMAP_THRESHOLD also stops glibc's dynamic adaptation, so the value holds.
  const bool mmap_ok = mallopt(M_MMAP_THRESHOLD, static_cast<int>(kHeapMmapThreshold)) == 1;
  const bool trim_ok = mallopt(M_TRIM_THRESHOLD, static_cast<int>(kHeapTrimThreshold)) == 1;
  return mmap_ok && trim_ok;
#else
  return true;
#endif
}

}  // namespace erfinv_stage
