#include "erfinv_stage/camera/camera_config.hpp"

#include <algorithm>
#include <vector>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

namespace {

void require_one_of(const std::string& name, const std::string& value,
                    const std::vector<std::string>& allowed) {
  if (std::find(allowed.begin(), allowed.end(), value) != allowed.end()) return;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + (a.empty() ? "'' (leave it)" : a);
  throw InvalidArgument(name, "'" + value + "'", "must be one of " + list);
}

}  // namespace

void validate(const CameraConfig& c) {
  require_one_of("pixel_format", c.pixel_format, {"Mono8", "Mono12", "Mono16"});
  require_one_of("exposure_mode", c.exposure_mode, {"", "Timed", "TriggerWidth"});
  require_one_of("trigger_mode", c.trigger_mode, {"On", "Off"});
  if (c.trigger_source.empty())
    throw InvalidArgument("trigger_source", "''", "must name a line (Line0) or Software");
  require_in_range("width", c.width, 0, 1 << 16);
  require_in_range("height", c.height, 0, 1 << 16);
  require_in_range("offset_x", c.offset_x, 0, 1 << 16);
  require_in_range("offset_y", c.offset_y, 0, 1 << 16);
  if (!std::isnan(c.exposure_time_us)) require_positive("exposure_time_us", c.exposure_time_us);
  if (!std::isnan(c.gain)) require_finite("gain", c.gain);
  require_in_range("buffer_count", c.buffer_count, 2, 256);
}

}  // namespace erfinv_stage
