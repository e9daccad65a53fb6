#include "erfinv_stage/ros/realtime_receiver.hpp"

#include <ros/poll_manager.h>

#include "erfinv_stage/timing/realtime.hpp"

namespace erfinv_stage {

std::string raise_thread(int priority, bool* raised) {
  *raised = true;
  if (priority <= 0) return "normal scheduling (priority 0)";
  RealtimeConfig c;
  c.priority = priority;
  c.lock_memory = false;
  const RealtimeStatus s = make_thread_realtime(c);
  if (s.fifo) return "SCHED_FIFO priority " + std::to_string(priority);
  *raised = false;
  std::string why;
  for (const std::string& w : s.warnings) why += (why.empty() ? "" : "; ") + w;
  return why;
}

RealtimeReceiver::RealtimeReceiver(int priority, bool raise_poll_thread) : priority_(priority) {
  if (raise_poll_thread && priority > 0) {
    network_ = "pending (raised at the poll thread's next iteration)";
    poll_listener_ = ros::PollManager::instance()->addPollThreadListener([this] {
      if (poll_raised_.exchange(true)) return;  // once: the listener runs at every iteration
      bool raised = false;
      note(&network_, raise_thread(priority_, &raised));
    });
  }
  thread_ = std::thread([this] {
    bool raised = false;
    note(&receiver_, raise_thread(priority_, &raised));
    while (!stop_) queue_.callAvailable(ros::WallDuration(0.05));
  });
}

RealtimeReceiver::~RealtimeReceiver() {
  // The listener first: it captures this, and removal waits for a running call under roscpp's lock.
  if (poll_listener_.connected()) ros::PollManager::instance()->removePollThreadListener(poll_listener_);
  stop_ = true;
  queue_.disable();
  thread_.join();
}

void RealtimeReceiver::note(std::string* what, const std::string& how) {
  std::lock_guard<std::mutex> lock(mutex_);
  *what = how;
}

std::string RealtimeReceiver::status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return "receiver: " + receiver_ + "; network thread: " + network_;
}

}  // namespace erfinv_stage
