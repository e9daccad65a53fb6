// What the camera driver sets on a GenICam camera each time it connects
// (config/aravis_camera.yaml documents every field).
#pragma once

#include <cmath>
#include <string>

namespace erfinv_stage {

struct CameraConfig {
  // Aravis device id ("Vendor-Model-Serial", "Fake_1", an IP address) or the serial number;
  // empty: the first camera found.
  std::string camera_id;
  std::string pixel_format = "Mono8";  // Mono8 | Mono12 | Mono16
  int width = 0;                       // pixels; 0: the largest the camera allows
  int height = 0;
  int offset_x = 0;
  int offset_y = 0;
  // Timed (the camera times the exposure) | TriggerWidth (the trigger pulse does) | "" (leave
  // the camera's setting: cameras without an ExposureMode feature expose Timed).
  std::string exposure_mode = "TriggerWidth";
  double exposure_time_us = NAN;  // ExposureTime or ExposureTimeAbs; NaN: leave it
  double gain = NAN;              // Gain, GainRaw or GainAbs, in the camera's unit; NaN: leave it
  std::string trigger_mode = "On";               // On | Off (free running)
  std::string trigger_source = "Line0";          // Line0 | Software | another line the camera has
  std::string trigger_activation = "RisingEdge"; // "" leaves it
  int buffer_count = 8;                          // buffers in the stream's pool
};

// Checks what can be checked without a camera (names, ranges). Throws InvalidArgument naming
// the field (as in the YAML), the value and the bound.
void validate(const CameraConfig& config);

}  // namespace erfinv_stage
