// The last few messages of one topic, for a worker thread that waits for a matching one (the
// capture coordinator waits for the exposure stamped at the trigger, the PSF of its trajectory).
// The subscription callback pushes; the worker waits. ROS-free: any message type, held by
// boost::shared_ptr<const Msg> as roscpp hands them out.
#pragma once

#include <boost/shared_ptr.hpp>

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>

namespace erfinv_stage {

template <class Msg>
class Inbox {
 public:
  using Ptr = boost::shared_ptr<const Msg>;

  // Keeps the newest `capacity` messages (>= 1); older ones are forgotten.
  explicit Inbox(std::size_t capacity = 8) : capacity_(capacity ? capacity : 1) {}

  void push(const Ptr& msg) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      items_.push_back(msg);
      while (items_.size() > capacity_) items_.pop_front();
    }
    changed_.notify_all();
  }

  void clear() {
    std::lock_guard<std::mutex> lock(mutex_);
    items_.clear();
  }

  std::size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return items_.size();
  }

  // The newest message for which `match` holds, waiting until `deadline` or until `stop()`
  // says to give up (polled at least every 20 ms). Null when none came.
  Ptr wait(const std::function<bool(const Msg&)>& match,
           std::chrono::steady_clock::time_point deadline, const std::function<bool()>& stop) {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      for (auto it = items_.rbegin(); it != items_.rend(); ++it)
        if (match(**it)) return *it;
      if (stop() || std::chrono::steady_clock::now() >= deadline) return nullptr;
      changed_.wait_for(lock, std::chrono::milliseconds(20));
    }
  }

  // The same with a timeout in seconds from now.
  Ptr wait_for(const std::function<bool(const Msg&)>& match, double seconds,
               const std::function<bool()>& stop) {
    return wait(match, deadline_in(seconds), stop);
  }

  static std::chrono::steady_clock::time_point deadline_in(double seconds) {
    return std::chrono::steady_clock::now() +
           std::chrono::duration_cast<std::chrono::steady_clock::duration>(
               std::chrono::duration<double>(seconds));
  }

 private:
  std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Ptr> items_;
};

}  // namespace erfinv_stage
