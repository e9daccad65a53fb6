// Keeps freed heap memory in the process instead of handing it back to the kernel.
// glibc returns a freed block above its mmap threshold (128 KB, then adapted) with munmap, and
// trims the top of the heap above its trim threshold: every image-sized buffer allocated again
// is then faulted in page by page. On a VM those faults are expensive: the experiment's
// 256x256 simulations took 1.38 million of them, 12 s of system time in a 19 s run, and
// 0.01 million with the thresholds below (measured with `perf stat -e page-faults`).
// (The stage driver's locked process goes further: timing/realtime.hpp prefault_heap.)
// The price is that a process keeps its peak heap (up to the trim threshold free) resident.
#pragma once

#include <cstddef>

namespace erfinv_stage {

// Blocks below this size come from the heap and are reused (glibc's ceiling: 32 MB on 64 bit).
constexpr std::size_t kHeapMmapThreshold = std::size_t(32) << 20;
// Free memory at the top of a heap kept before it is trimmed.
constexpr std::size_t kHeapTrimThreshold = std::size_t(256) << 20;

// Sets both thresholds for the whole process (idempotent; a no-op off glibc). Returns false
// when the C library refused a value. Call it before large buffers are allocated.
bool retain_freed_heap_memory();

}  // namespace erfinv_stage
