// Where the mock camera's short frames (for motion estimation) come from, and so what one camera
// can physically see:
//   second_camera  a separate tracking camera on the carriage, free-running at stream_rate
//                  during the move (the long-exposure camera cannot stream while it exposes);
//   pulse_train    the same camera in trigger-width mode: the stage driver's short trigger
//                  pulses before and after the long exposure pulse (trigger/pre_frames,
//                  post_frames); frames only outside the long exposure;
//   none           no frames: refinement cannot run, the executed PSF is used.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace erfinv_stage {

class CaptureRenderer;

enum class StreamMode { SecondCamera, PulseTrain, None };
std::string to_string(StreamMode mode);
StreamMode stream_mode_from_string(const std::string& name);  // second_camera | pulse_train | none

// One short frame on the motion's time base: stamped `stamp` (what the camera's driver reports),
// integrating `exposure` s centred at `centre` (when the sensor really saw the carriage).
struct StreamFrameTime {
  double stamp = 0, centre = 0, exposure = 0;
};

// second_camera: capture.stream_times(), stamp = centre, stream_exposure long. pulse_train: one
// frame per trigger pulse [rise, fall], stamped at the pulse centre on the trigger's clock and
// seen `trigger_latency` later (the camera's trigger-to-exposure delay); their views are checked
// against the scene. none: no frames. Throws InvalidArgument when views leave the scene.
std::vector<StreamFrameTime> stream_frame_times(StreamMode mode, const CaptureRenderer& capture,
                                                const std::vector<std::pair<double, double>>& pulses,
                                                double trigger_latency, double stream_exposure);

}  // namespace erfinv_stage
