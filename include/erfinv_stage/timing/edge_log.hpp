// The edges a StepExecutor has played so far, readable while it plays: a fixed-capacity log
// with one writer (the step thread) and any number of readers (the driver's worker, building
// the exposure, the executed PSF and the motion while the move still runs).
// The writer never locks and never allocates: append() copies the record into room reserved by
// reset() and publishes the new size (release); readers copy what is published (acquire). The
// mutex only keeps reset() (which frees and allocates) away from a reader mid-copy; reset() is
// called while nothing appends (before the step thread starts).
#pragma once

#include <atomic>
#include <cstdint>
#include <cstddef>
#include <memory>
#include <mutex>
#include <vector>

#include "erfinv_stage/timing/drive_backend.hpp"

namespace erfinv_stage {

// One edge as played: when it was due, when it was written, on which line.
struct EdgeRecord {
  std::int64_t scheduled_ns = 0, actual_ns = 0;
  DriveLine line = DriveLine::kStep;
  bool active = false;
  bool stop_ramp = false;
  std::int32_t step = -1;
};

class EdgeLog {
 public:
  // Empties the log and makes room for `capacity` records. Not while append() may run.
  void reset(std::size_t capacity);
  // The writer's: records `edge`, or drops it (overflowed()) when the log is full.
  void append(const EdgeRecord& edge) noexcept {
    const std::size_t n = size_.load(std::memory_order_relaxed);
    if (n >= capacity_) {
      overflowed_.store(true, std::memory_order_relaxed);
      return;
    }
    buffer_[n] = edge;
    size_.store(n + 1, std::memory_order_release);
  }
  // Appends the records from index `from` on to *out and returns how many are recorded (a
  // return below `from`: the log was reset since, read again from 0).
  std::size_t copy_since(std::size_t from, std::vector<EdgeRecord>* out) const;
  std::size_t size() const { return size_.load(std::memory_order_acquire); }
  // Records were dropped (the play outgrew its reserve): what was read is a prefix, never whole.
  bool overflowed() const { return overflowed_.load(std::memory_order_relaxed); }

 private:
  mutable std::mutex reset_mutex_;  // reset() against readers; never the writer
  std::unique_ptr<EdgeRecord[]> buffer_;
  std::size_t capacity_ = 0;
  std::atomic<std::size_t> size_{0};
  std::atomic<bool> overflowed_{false};
};

}  // namespace erfinv_stage
