#include <gtest/gtest.h>

#include <malloc.h>

#include <cstdlib>
#include <cstring>

#include "erfinv_stage/core/heap_retention.hpp"

using namespace erfinv_stage;

// An image-sized block below the threshold comes from the heap, and stays there when freed:
// the next buffer of that size is not faulted in again.
TEST(HeapRetention, AFreedImageBufferStaysInTheProcess) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "under ASan its allocator replaces glibc's: mallopt has nothing to tune";
#endif
  ASSERT_TRUE(retain_freed_heap_memory());
  const std::size_t bytes = kHeapMmapThreshold - (std::size_t(1) << 20);  // 31 MB
  const struct mallinfo2 before = mallinfo2();
  char* block = static_cast<char*>(std::malloc(bytes));
  ASSERT_NE(block, nullptr);
  std::memset(block, 1, bytes);
  const struct mallinfo2 held = mallinfo2();
  EXPECT_EQ(held.hblkhd, before.hblkhd) << "the block was mmapped, so its pages go back at free";
  std::free(block);
  const struct mallinfo2 after = mallinfo2();
  EXPECT_EQ(after.arena, held.arena) << "the heap was trimmed: its pages went back to the kernel";
  EXPECT_GE(after.fordblks, bytes) << "the freed block is not kept as free heap";
  EXPECT_TRUE(retain_freed_heap_memory());  // idempotent
}
