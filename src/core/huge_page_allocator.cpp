#include "erfinv_stage/core/huge_page_allocator.hpp"

#include <opencv2/core.hpp>

#include <cstdlib>
#include <new>

#ifdef __linux__
#include <sys/mman.h>
#endif

namespace erfinv_stage {
namespace {

constexpr std::size_t kHugePage = std::size_t(2) << 20;
constexpr std::size_t kLarge = std::size_t(4) << 20;

class HugePageAllocator : public cv::MatAllocator {
 public:
  cv::UMatData* allocate(int dims, const int* sizes, int type, void* data0, std::size_t* step,
                         cv::AccessFlag, cv::UMatUsageFlags) const override {
    std::size_t total = CV_ELEM_SIZE(type);
    for (int i = dims - 1; i >= 0; --i) {  // dense steps, unless the caller's data has its own
      if (step) {
        if (data0 && step[i] != cv::Mat::AUTO_STEP)
          total = step[i];
        else
          step[i] = total;
      }
      total *= static_cast<std::size_t>(sizes[i]);
    }
    auto* u = new cv::UMatData(this);
    u->size = total;
    if (data0) {
      u->data = u->origdata = static_cast<uchar*>(data0);
      u->flags |= cv::UMatData::USER_ALLOCATED;
      return u;
    }
    u->data = u->origdata = static_cast<uchar*>(allocate_bytes(total));
    return u;
  }

  bool allocate(cv::UMatData* u, cv::AccessFlag, cv::UMatUsageFlags) const override {
    return u != nullptr;
  }

  void deallocate(cv::UMatData* u) const override {
    if (!u) return;
    CV_Assert(u->urefcount == 0 && u->refcount == 0);
    if (!(u->flags & cv::UMatData::USER_ALLOCATED)) {
      if (u->size >= kLarge)
        std::free(u->origdata);
      else
        cv::fastFree(u->origdata);
    }
    delete u;
  }

 private:
  static void* allocate_bytes(std::size_t bytes) {
    if (bytes < kLarge) return cv::fastMalloc(bytes);
    void* p = nullptr;
    if (posix_memalign(&p, kHugePage, bytes) != 0) throw std::bad_alloc();
#ifdef MADV_HUGEPAGE
    madvise(p, bytes / kHugePage * kHugePage, MADV_HUGEPAGE);  // advice only: errors ignored
#endif
    return p;
  }
};

}  // namespace

void use_huge_pages_for_large_images() {
  static HugePageAllocator allocator;  // lives as long as any Mat it allocated
  cv::Mat::setDefaultAllocator(&allocator);
}

}  // namespace erfinv_stage
