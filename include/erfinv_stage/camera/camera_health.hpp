// The camera's diagnostics, ROS-free: level, summary and key/value pairs from the supervisor's
// status and the stamper's statistics (the nodelet copies them into diagnostic_updater).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "erfinv_stage/camera/camera_supervisor.hpp"
#include "erfinv_stage/camera/frame_stamper.hpp"

namespace erfinv_stage {

struct CameraHealth {
  enum Level { kOk = 0, kWarn = 1, kError = 2 };  // diagnostic_msgs' levels
  Level level = kOk;
  std::string summary;
  std::vector<std::pair<std::string, std::string>> values;
};

// `previous` holds the counters of the last report: a missed trigger or a broken buffer since
// then is a WARN; a camera that is not streaming an ERROR.
CameraHealth assess_camera(const CameraStatus& status, const StamperStats& stamps,
                           double frame_rate_hz, const CameraStatus* previous,
                           const StamperStats* previous_stamps);

}  // namespace erfinv_stage
