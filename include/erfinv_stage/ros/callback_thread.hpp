// A ROS callback queue with a spinner thread of its own. A nodelet's callbacks share one
// single-threaded queue: a service that blocks (move_to waits for the carriage to rest) holds
// back every other callback of the nodelet behind it -- the stop service included. Callbacks
// advertised on handle() run here instead, whatever the nodelet's queue is doing.
#pragma once

#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <memory>

namespace erfinv_stage {

class CallbackThread {
 public:
  CallbackThread() : spinner_(1, &queue_) { spinner_.start(); }
  ~CallbackThread() {
    spinner_.stop();
    queue_.disable();
    queue_.clear();
  }
  CallbackThread(const CallbackThread&) = delete;
  CallbackThread& operator=(const CallbackThread&) = delete;

  // `base` (same namespace, same remappings) with its callbacks on this thread.
  ros::NodeHandle handle(const ros::NodeHandle& base) {
    ros::NodeHandle nh(base);
    nh.setCallbackQueue(&queue_);
    return nh;
  }

 private:
  ros::CallbackQueue queue_;
  ros::AsyncSpinner spinner_;
};

}  // namespace erfinv_stage
