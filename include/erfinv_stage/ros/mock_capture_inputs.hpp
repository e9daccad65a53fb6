// What the mock camera renders one capture from, read from the stage driver's exposure event and
// the motion it renders (the mock's ~ground_truth, or any executed trajectory), on the motion's
// time base (s from its header.stamp):
//  - the long exposure: the motion message's exposure_start/end when it has them (the mock's
//    ground truth: when the sensor really integrated, trigger latency included), else the
//    event's trigger edges;
//  - the trigger latency: that window's start minus the trigger rise (0 for an executed motion);
//  - the frame pulses (pulse_train): the event's frame_starts/ends.
#pragma once

#include <erfinv_stage/ExposureEvent.h>
#include <erfinv_stage/StageTrajectory.h>

#include <utility>
#include <vector>

namespace erfinv_stage {

struct MockCaptureInputs {
  double t_begin = 0, t_end = 0;  // s, the long exposure
  double trigger_latency = 0;     // s
  std::vector<std::pair<double, double>> pulses;  // s, [rise, fall] on the trigger's clock
};

// Throws InvalidArgument when frame_starts and frame_ends differ in size.
MockCaptureInputs mock_capture_inputs(const ExposureEvent& event, const StageTrajectory& motion);

}  // namespace erfinv_stage
