#include "erfinv_stage/ros/mock_capture_jobs.hpp"

#include <algorithm>

#include "recent_entries.hpp"

namespace erfinv_stage {

MockCaptureJobs::Entry& MockCaptureJobs::entry(const std::string& id) {
  return recent_entry(entries_, order_, capacity_, id);
}

std::optional<MockCaptureJob> MockCaptureJobs::next(const std::string& id) {
  Entry& e = entries_.at(id);
  if (!e.event) return std::nullopt;
  MockCaptureJob job;
  job.exposure = *e.event;
  if (!e.exposure_rendered) {
    if (!e.whole && !e.early) return std::nullopt;
    job.exposure_motion = e.whole ? e.whole : e.early;
    e.exposure_rendered = true;
  }
  if (e.whole) {
    job.stream_motion = e.whole;
    forget_entry(entries_, order_, id);
    finished_.push_back(id);
    if (finished_.size() > capacity_) finished_.pop_front();
  }
  if (!job.exposure_motion && !job.stream_motion) return std::nullopt;
  return job;
}

std::optional<MockCaptureJob> MockCaptureJobs::add_exposure(const ExposureEvent& event) {
  if (std::find(finished_.begin(), finished_.end(), event.trajectory_id) != finished_.end())
    return std::nullopt;  // a repeated event of a capture already rendered
  entry(event.trajectory_id).event = event;
  return next(event.trajectory_id);
}

std::optional<MockCaptureJob> MockCaptureJobs::add_exposed_motion(const StageTrajectory& motion) {
  const std::string& id = motion.trajectory_id;
  if (std::find(finished_.begin(), finished_.end(), id) != finished_.end()) return std::nullopt;
  Entry& e = entry(id);
  if (e.exposure_rendered) return std::nullopt;
  e.early = std::make_shared<const StageTrajectory>(motion);
  return next(id);
}

std::optional<MockCaptureJob> MockCaptureJobs::add_motion(const StageTrajectory& motion) {
  const std::string& id = motion.trajectory_id;
  if (std::find(finished_.begin(), finished_.end(), id) != finished_.end()) return std::nullopt;
  entry(id).whole = std::make_shared<const StageTrajectory>(motion);
  return next(id);
}

std::size_t MockCaptureJobs::exposures_waiting() const {
  return static_cast<std::size_t>(std::count_if(entries_.begin(), entries_.end(), [](const auto& kv) {
    return kv.second.event && !kv.second.exposure_rendered;
  }));
}

std::size_t MockCaptureJobs::motions_waiting() const {
  return static_cast<std::size_t>(std::count_if(entries_.begin(), entries_.end(), [](const auto& kv) {
    return !kv.second.event && (kv.second.early || kv.second.whole);
  }));
}

MockCaptureEcho::Entry& MockCaptureEcho::entry(const std::string& id) {
  return recent_entry(entries_, order_, capacity_, id);
}

std::optional<ExposureEvent> MockCaptureEcho::due(const std::string& id) {
  auto it = entries_.find(id);
  if (it == entries_.end() || !it->second.event || !it->second.stream) return std::nullopt;
  std::optional<ExposureEvent> ev = std::move(it->second.event);
  forget_entry(entries_, order_, id);
  return ev;
}

std::optional<ExposureEvent> MockCaptureEcho::exposure_out(const ExposureEvent& event) {
  const std::string& id = event.trajectory_id;
  entry(id).event = event;
  return due(id);
}

std::optional<ExposureEvent> MockCaptureEcho::stream_out(const std::string& trajectory_id) {
  entry(trajectory_id).stream = true;
  return due(trajectory_id);
}

}  // namespace erfinv_stage
