// A cv::Mat allocator that asks the kernel for transparent huge pages (madvise MADV_HUGEPAGE)
// for large buffers. A one-shot process (erfinv_deblur, erfinv_experiment) touches each of its
// ~10 MB image buffers for the first time once: with 4 KB pages that is ~2400 page faults per
// buffer, on a VM a large part of a 1936x1216 restoration (30 000 faults, ~30 % of its CPU time,
// measured); with 2 MB pages, a handful. Long-running nodes reuse their heap and need no help.
// Buffers below 4 MB, and systems without THP, fall back to ordinary allocation.
#pragma once

namespace erfinv_stage {

// Makes the allocator OpenCV's default for the rest of the process (idempotent). Call it at
// the start of main(), before images are allocated.
void use_huge_pages_for_large_images();

}  // namespace erfinv_stage
