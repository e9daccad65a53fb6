#include "erfinv_stage/camera/camera_health.hpp"

#include <cmath>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

namespace {

std::string us(double s) { return std::isfinite(s) ? number(s * 1e6) : "n/a"; }

}  // namespace

CameraHealth assess_camera(const CameraStatus& st, const StamperStats& sp, double rate,
                           const CameraStatus* prev, const StamperStats* prev_sp) {
  CameraHealth h;
  auto add = [&](const std::string& k, const std::string& v) { h.values.emplace_back(k, v); };
  const StreamCounters& c = st.counters;
  add("state", to_string(st.state));
  add("camera", st.camera.id.empty() ? "none" : st.camera.id);
  add("vendor_model", st.camera.vendor + " " + st.camera.model);
  add("serial", st.camera.serial);
  add("protocol", st.camera.protocol);
  add("stream_receiver", st.camera.stream_receiver.empty() ? "n/a" : st.camera.stream_receiver);
  add("frame_rate_hz", number(rate));
  add("frames_published", std::to_string(sp.frames));
  add("triggers_matched", std::to_string(sp.matched));
  add("triggers_missed", std::to_string(sp.missed));
  std::string missed_ids;
  for (const auto& id : sp.last_missed) missed_ids += (missed_ids.empty() ? "" : ", ") + id;
  add("triggers_missed_last", missed_ids.empty() ? "none" : missed_ids);
  add("buffers_incomplete", std::to_string(c.incomplete));
  add("buffers_incomplete_last", c.last_incomplete.empty() ? "none" : c.last_incomplete);
  add("buffers_returned_unused", std::to_string(c.unused));
  add("frames_dropped_underrun", std::to_string(c.underruns));
  add("frames_dropped_id_gaps", std::to_string(c.frame_id_gaps));
  add("stamp_offset_s", number(sp.offset_s));
  add("stamp_offset_residual_rms_us", us(sp.residual_rms_s));
  add("stamp_offset_residual_max_us", us(sp.residual_max_s));
  add("stamp_offset_rate_ppm", number(sp.rate_ppm));
  add("stamp_offset_samples", std::to_string(sp.offset_samples));
  add("camera_stamp_minus_exposure_start_us", us(sp.last_stamp_error_s));
  add("temperature_c", st.temperature_c ? number(*st.temperature_c) : "n/a (no DeviceTemperature)");
  add("pixel_format", st.settings.pixel_format);
  add("size", std::to_string(st.settings.width) + " x " + std::to_string(st.settings.height));
  add(st.settings.exposure.name.empty() ? "exposure" : st.settings.exposure.name,
      number(st.settings.exposure_time_us));
  add("exposure_mode", st.settings.exposure_mode.empty() ? "n/a" : st.settings.exposure_mode);
  add(st.settings.gain.name.empty() ? "gain" : st.settings.gain.name, number(st.settings.gain_value));
  add("trigger", st.settings.trigger_mode + " " + st.settings.trigger_source + " " +
                     st.settings.trigger_activation);
  add("connects", std::to_string(st.connects));
  add("losses", std::to_string(st.losses));
  add("reason", st.reason);
  if (!st.retry_error.empty()) add("last_retry", st.retry_error);

  if (st.state != CameraState::kStreaming) {
    h.level = CameraHealth::kError;
    h.summary = std::string("camera ") + to_string(st.state) + ": " + st.reason;
    return h;
  }
  h.summary = "streaming";
  if (prev_sp && sp.missed > prev_sp->missed) {
    h.level = CameraHealth::kWarn;
    h.summary = std::to_string(sp.missed - prev_sp->missed) + " announced trigger(s) without a frame (" +
                missed_ids + ")";
  } else if (prev && (c.incomplete > prev->counters.incomplete || c.underruns > prev->counters.underruns ||
                      c.frame_id_gaps > prev->counters.frame_id_gaps)) {
    h.level = CameraHealth::kWarn;
    h.summary = "frames lost: " + std::to_string(c.incomplete - prev->counters.incomplete) +
                " incomplete, " + std::to_string(c.underruns - prev->counters.underruns) +
                " underruns, " + std::to_string(c.frame_id_gaps - prev->counters.frame_id_gaps) +
                " id gaps since the last report";
  }
  return h;
}

}  // namespace erfinv_stage
