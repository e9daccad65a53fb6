// The last line of defence of every ROS callback (subscription, timer, service): an exception
// that leaves a callback reaches roscpp's spinner, std::terminate, and takes the whole nodelet
// manager -- and the stage driver with it -- down. guarded() runs the body and turns anything it
// throws into a throttled error naming the callback; the message is dropped. Validation at the
// boundary (conversions.hpp, ros_time.hpp) should give the reason first: this is the backstop.
//
//   sub_ = nh.subscribe<Msg>("topic", 4, guarded_callback<Msg>("topic", [this](const auto& m) {...}));
//   void on_timer(const ros::TimerEvent&) { guarded("poll", [&] { ... }); }
#pragma once

#include <ros/console.h>

#include <boost/shared_ptr.hpp>

#include <exception>
#include <string>
#include <utility>

namespace erfinv_stage {

// Runs f(); returns false (after logging, at most every 5 s per callback name) if it threw.
template <class F>
bool guarded(const std::string& callback, F&& f) noexcept {
  try {
    std::forward<F>(f)();
    return true;
  } catch (const std::exception& e) {
    ROS_ERROR_STREAM_THROTTLE(5.0, callback << ": dropped: " << e.what());
  } catch (...) {
    ROS_ERROR_STREAM_THROTTLE(5.0, callback << ": dropped: unknown exception");
  }
  return false;
}

// A subscription callback for Msg that runs `f` under guarded().
template <class Msg, class F>
auto guarded_callback(std::string callback, F f) {
  return [callback = std::move(callback), f = std::move(f)](const boost::shared_ptr<const Msg>& m) {
    guarded(callback, [&] { f(m); });
  };
}

}  // namespace erfinv_stage
