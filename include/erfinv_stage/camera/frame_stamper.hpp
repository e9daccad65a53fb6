// The time stamp of every camera frame, thread-safe: the stream thread adds frames, a ROS
// callback announces triggers, a timer ticks. Announced frames carry their trigger's exposure
// start (TriggerMatcher); the others their camera timestamp on the host clock
// (ClockOffsetEstimator). Frames go to the sink in arrival order, under the lock, so the order
// holds across threads; the sink must not block (a ROS publish does not).
#pragma once

#include <any>
#include <cmath>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "erfinv_stage/camera/clock_offset_estimator.hpp"
#include "erfinv_stage/camera/trigger_matcher.hpp"

namespace erfinv_stage {

struct StamperStats {
  std::uint64_t frames = 0, matched = 0, missed = 0;
  double offset_s = 0, residual_rms_s = 0, residual_max_s = 0, rate_ppm = 0;
  std::size_t offset_samples = 0, offset_resets = 0;
  // Matched frames: mapped camera stamp - exposure start, the last one (NaN before any): how
  // wrong the camera's stamp alone would have been.
  double last_stamp_error_s = NAN;
  std::vector<std::string> last_missed;  // trajectory ids of the newest missed triggers
};

class FrameStamper {
 public:
  using Sink = std::function<void(ReleasedFrame&&)>;
  FrameStamper(std::int64_t hold_ns, std::size_t offset_window, Sink sink);

  // A frame: its camera timestamp (0 when the camera gives none) and host arrival time.
  void add_frame(std::uint64_t frame_id, std::int64_t camera_ns, std::int64_t arrival_ns,
                 std::any payload, std::int64_t now_ns);
  void announce(AnnouncedTrigger trigger, std::int64_t now_ns);
  void tick(std::int64_t now_ns);
  // The camera was lost: held frames go out, pending triggers are missed; its clock restarts.
  void camera_lost();
  // Newly missed triggers since the last call (for a warning naming them).
  std::vector<AnnouncedTrigger> take_missed();
  StamperStats stats() const;

 private:
  void release(std::int64_t now_ns);
  void emit(std::vector<ReleasedFrame>&& frames);

  mutable std::mutex mutex_;
  ClockOffsetEstimator offset_;
  TriggerMatcher matcher_;
  Sink sink_;
  StamperStats stats_;
  std::vector<AnnouncedTrigger> missed_;
};

}  // namespace erfinv_stage
