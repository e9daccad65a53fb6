#include "erfinv_stage/ros/capture_monitor_feed.hpp"

#include <ros/console.h>

#include <sstream>

#include "erfinv_stage/ros/conversions.hpp"

namespace erfinv_stage {

std::vector<std::string> split_topics(const std::string& list) {
  std::string spaced = list;
  for (char& c : spaced)
    if (c == ',') c = ' ';
  std::istringstream in(spaced);
  std::vector<std::string> out;
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

template <class M, class F>
void CaptureMonitorFeed::listen(ros::NodeHandle& nh, const std::string& topic, F feed) {
  if (topic.empty()) return;
  // Latched topics (the plan, the report) arrive on subscribing; a capture sends few messages.
  subs_.push_back(nh.subscribe<M>(topic, 4, [this, topic, feed](const typename M::ConstPtr& msg) {
    try {
      if (feed(*msg)) {
        ++messages_;
        if (changed_) changed_();
      }
    } catch (const std::exception& e) {
      last_error_ = topic + ": " + e.what();
      ROS_WARN_STREAM_THROTTLE(5.0, "capture monitor: dropped a message on " << last_error_);
    }
  }));
}

CaptureMonitorFeed::CaptureMonitorFeed(ros::NodeHandle nh, const CaptureMonitorTopics& topics,
                                       CaptureMonitor& monitor, Changed changed)
    : topics_(topics), monitor_(monitor), changed_(std::move(changed)) {
  const auto trajectory = [this](const StageTrajectory& m) {
    return monitor_.set_trajectory(monitor_kind(m), to_monitor(m));
  };
  for (const std::string* t : {&topics_.trajectory, &topics_.executed, &topics_.measured})
    listen<StageTrajectory>(nh, *t, trajectory);
  listen<ExposureEvent>(nh, topics_.exposure,
                        [this](const ExposureEvent& m) { return monitor_.set_exposure(to_monitor(m)); });
  listen<EdgeLateness>(nh, topics_.lateness, [this](const EdgeLateness& m) {
    return monitor_.set_lateness(m.trajectory_id, from_msg(m));
  });
  for (const std::string& t : topics_.psfs)
    listen<PSF>(nh, t, [this](const PSF& m) { return monitor_.set_psf(to_monitor(m)); });
  listen<CaptureReport>(nh, topics_.report,
                        [this](const CaptureReport& m) { return monitor_.set_report(to_monitor(m)); });
}

}  // namespace erfinv_stage
