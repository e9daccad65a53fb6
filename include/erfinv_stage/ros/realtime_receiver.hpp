// The mock camera's receive path for the motion slices at real-time priority. A slice otherwise
// reaches the stream worker through two normal-priority threads: roscpp's poll thread, which
// reads every socket of the process, and a nodelet worker, which runs the callback. On two
// cores that also carry the step thread, the tracker and the long exposure, either can wait for
// a time slice for milliseconds.
//  - RealtimeReceiver: a callback queue of its own (subscribe(), or queue() in
//    ros::SubscribeOptions), served by a thread at SCHED_FIFO `priority`.
//  - with raise_poll_thread, roscpp's poll thread goes to the same priority from its next
//    iteration (ros::PollManager's poll-thread listener). That thread is the whole process's:
//    it stays raised after the receiver is gone.
// Priority 0: normal scheduling, the same paths otherwise. Where SCHED_FIFO is not permitted
// the threads run at normal priority and status() says why.
#pragma once

#include <ros/callback_queue.h>
#include <ros/node_handle.h>

#include <boost/signals2/connection.hpp>

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <utility>

namespace erfinv_stage {

// Puts the calling thread at SCHED_FIFO `priority` (0: normal scheduling, left as it is; memory
// is not locked). Returns what it runs at, with the reason where the OS refused (then false in
// *raised).
std::string raise_thread(int priority, bool* raised);

class RealtimeReceiver {
 public:
  RealtimeReceiver(int priority, bool raise_poll_thread);
  ~RealtimeReceiver();  // stops the poll-thread listener, then the thread (after its callback)
  RealtimeReceiver(const RealtimeReceiver&) = delete;
  RealtimeReceiver& operator=(const RealtimeReceiver&) = delete;

  ros::CallbackQueue* queue() { return &queue_; }
  // nh.subscribe with the callbacks on this receiver's thread.
  template <class M, class F>
  ros::Subscriber subscribe(ros::NodeHandle& nh, const std::string& topic, std::uint32_t queue_size,
                            F&& callback, const ros::TransportHints& hints) {
    ros::SubscribeOptions o = ros::SubscribeOptions::create<M>(topic, queue_size, std::forward<F>(callback),
                                                                ros::VoidConstPtr(), &queue_);
    o.transport_hints = hints;
    return nh.subscribe(o);
  }
  // "receiver: <how it runs>; network thread: <how it runs>" (pending until each has started).
  std::string status() const;

 private:
  void note(std::string* what, const std::string& how);

  const int priority_;
  ros::CallbackQueue queue_;
  std::atomic<bool> stop_{false}, poll_raised_{false};
  mutable std::mutex mutex_;  // the two below
  std::string receiver_ = "starting", network_ = "normal scheduling (not raised)";
  boost::signals2::connection poll_listener_;
  std::thread thread_;  // last: it uses the members above
};

}  // namespace erfinv_stage
