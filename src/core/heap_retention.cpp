#include "erfinv_stage/core/heap_retention.hpp"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace erfinv_stage {

// Each glibc arena keeps its own peak, so a process with many threads should run with few
// arenas: the launch files start the image manager with MALLOC_ARENA_MAX=1 (its RSS then stays
// flat over a soak; with glibc's 8 per core it crept up arena by arena). mallopt(M_ARENA_MAX)
// here would come too late: a nodelet's threads already have their arenas.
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
