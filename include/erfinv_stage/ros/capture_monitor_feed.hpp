// Feeds a CaptureMonitor (monitor/capture_monitor.hpp) from the topics of a capture: the rviz
// Capture Monitor panel and erfinv_capture --plots listen the same way. Trajectories are sorted
// by their kind field, PSFs by their source field, so any topic may carry any of them (the
// planner's, the driver's and the motion estimator's PSF topics are all listened to).
//
// The callbacks run on the node handle's callback queue (rviz: its main thread; a tool: its own
// queue). A message that cannot be read is dropped with a (throttled) warning and kept as
// last_error(); nothing throws out of a callback.
#pragma once

#include <ros/node_handle.h>
#include <ros/subscriber.h>

#include <functional>
#include <string>
#include <vector>

#include "erfinv_stage/monitor/capture_monitor.hpp"

namespace erfinv_stage {

struct CaptureMonitorTopics {
  std::string trajectory = "/planner/trajectory";
  std::string executed = "/stage_driver/executed";
  std::string measured = "/motion_estimator/measured";
  std::string exposure = "/stage_driver/exposure";
  std::string lateness = "/stage_driver/lateness";
  // Every PSF topic; the driver's executed PSF (stage_driver/psf) may not exist yet: harmless.
  std::vector<std::string> psfs = {"/planner/psf", "/stage_driver/psf", "/motion_estimator/psf"};
  std::string report = "/coordinator/report";
};

// A comma- or space-separated list of topics (the panel's PSF field), empty entries dropped.
std::vector<std::string> split_topics(const std::string& list);

class CaptureMonitorFeed {
 public:
  using Changed = std::function<void()>;
  // Subscribes at once; an empty topic name is not subscribed. `monitor` must outlive the feed.
  CaptureMonitorFeed(ros::NodeHandle nh, const CaptureMonitorTopics& topics,
                     CaptureMonitor& monitor, Changed changed = nullptr);

  const CaptureMonitorTopics& topics() const { return topics_; }
  const std::string& last_error() const { return last_error_; }
  std::size_t messages() const { return messages_; }  // taken so far

 private:
  template <class M, class F>
  void listen(ros::NodeHandle& nh, const std::string& topic, F feed);

  CaptureMonitorTopics topics_;
  CaptureMonitor& monitor_;
  Changed changed_;
  std::vector<ros::Subscriber> subs_;
  std::string last_error_;
  std::size_t messages_ = 0;
};

}  // namespace erfinv_stage
