#include "erfinv_stage/timing/edge_log.hpp"

namespace erfinv_stage {

void EdgeLog::reset(std::size_t capacity) {
  std::lock_guard<std::mutex> lock(reset_mutex_);
  size_.store(0, std::memory_order_relaxed);
  overflowed_.store(false, std::memory_order_relaxed);
  if (capacity != capacity_) {
    buffer_.reset();
    buffer_ = std::make_unique<EdgeRecord[]>(capacity);  // value-initialised: the pages touched now
    capacity_ = capacity;
  }
}

std::size_t EdgeLog::copy_since(std::size_t from, std::vector<EdgeRecord>* out) const {
  std::lock_guard<std::mutex> lock(reset_mutex_);
  const std::size_t n = size_.load(std::memory_order_acquire);
  if (out && from < n) out->insert(out->end(), buffer_.get() + from, buffer_.get() + n);
  return n;
}

}  // namespace erfinv_stage
