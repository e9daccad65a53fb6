#include "erfinv_stage/ros/mock_capture_inputs.hpp"

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/ros/ros_time.hpp"

namespace erfinv_stage {

MockCaptureInputs mock_capture_inputs(const ExposureEvent& ev, const StageTrajectory& tr) {
  MockCaptureInputs in;
  const double rise = seconds_between(ev.start, tr.header.stamp);
  in.t_begin = rise;
  in.t_end = seconds_between(ev.end, tr.header.stamp);
  if (tr.exposure_end > tr.exposure_start) {
    in.t_begin = tr.exposure_start;
    in.t_end = tr.exposure_end;
    in.trigger_latency = tr.exposure_start - rise;
  }
  if (ev.frame_starts.size() != ev.frame_ends.size())
    throw InvalidArgument("exposure frame_ends size", static_cast<double>(ev.frame_ends.size()),
                          "must equal frame_starts' " + std::to_string(ev.frame_starts.size()));
  for (std::size_t k = 0; k < ev.frame_starts.size(); ++k)
    in.pulses.emplace_back(seconds_between(ev.frame_starts[k], tr.header.stamp),
                           seconds_between(ev.frame_ends[k], tr.header.stamp));
  return in;
}

}  // namespace erfinv_stage
