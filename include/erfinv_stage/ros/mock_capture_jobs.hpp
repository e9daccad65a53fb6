// Which work the mock camera does for a capture, from three inputs keyed by trajectory id: the
// exposure event, the motion up to just past the exposure (the mock stage's
// ~exposed_ground_truth, mid-move; optional) and the whole move's motion (~ground_truth, at the
// move's end). The long exposure is rendered as soon as the event and either motion are there,
// from the first motion that came; the stream and the exposure echo need the whole move. So a
// capture gives one job (everything, when the whole motion came first) or two (the exposure,
// then the stream), in that order; the nodelet renders the exposure and the stream on separate
// workers. Only the last `capacity` unfinished captures are kept; a
// late early motion of a capture already rendered is dropped. Not thread-safe: the caller holds
// its lock. ROS-free apart from the message types.
#pragma once

#include <erfinv_stage/ExposureEvent.h>
#include <erfinv_stage/StageTrajectory.h>

#include <cstddef>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>

namespace erfinv_stage {

struct MockCaptureJob {
  ExposureEvent exposure;
  std::shared_ptr<const StageTrajectory> exposure_motion;  // render the long exposure from it; null: done
  std::shared_ptr<const StageTrajectory> stream_motion;    // the whole move: stream + echo; null: later
};

class MockCaptureJobs {
 public:
  explicit MockCaptureJobs(std::size_t capacity = 8) : capacity_(capacity ? capacity : 1) {}

  std::optional<MockCaptureJob> add_exposure(const ExposureEvent& event);
  std::optional<MockCaptureJob> add_exposed_motion(const StageTrajectory& motion);  // early
  std::optional<MockCaptureJob> add_motion(const StageTrajectory& motion);          // whole move

  std::size_t exposures_waiting() const;  // events without any motion yet
  std::size_t motions_waiting() const;    // motions without their event yet

 private:
  struct Entry {
    std::optional<ExposureEvent> event;
    std::shared_ptr<const StageTrajectory> early, whole;
    bool exposure_rendered = false;
  };
  Entry& entry(const std::string& id);
  std::optional<MockCaptureJob> next(const std::string& id);

  std::size_t capacity_;
  std::map<std::string, Entry> entries_;
  std::deque<std::string> order_;     // unfinished ids, oldest first
  std::deque<std::string> finished_;  // the last `capacity_` finished ids
};

// When the camera/exposure echo is due: once the capture's long exposure (with its event) and
// its stream's last frame are both out, whichever comes last (the stream is rendered on its own
// worker, mid-move from slices or after the move). Each returns the event to echo, once. Only the
// last `capacity` captures are kept. Not thread-safe.
class MockCaptureEcho {
 public:
  explicit MockCaptureEcho(std::size_t capacity = 8) : capacity_(capacity ? capacity : 1) {}
  std::optional<ExposureEvent> exposure_out(const ExposureEvent& event);
  std::optional<ExposureEvent> stream_out(const std::string& trajectory_id);

 private:
  struct Entry {
    std::optional<ExposureEvent> event;
    bool stream = false;
  };
  Entry& entry(const std::string& id);
  std::optional<ExposureEvent> due(const std::string& id);
  std::size_t capacity_;
  std::map<std::string, Entry> entries_;
  std::deque<std::string> order_;
};

}  // namespace erfinv_stage
