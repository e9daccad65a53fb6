#include <gtest/gtest.h>

#include <algorithm>

#include "erfinv_stage/camera/camera_health.hpp"

using namespace erfinv_stage;

namespace {

std::string value(const CameraHealth& h, const std::string& key) {
  for (const auto& kv : h.values)
    if (kv.first == key) return kv.second;
  return "(missing)";
}

}  // namespace

TEST(CameraHealth, LevelsAndValues) {
  CameraStatus st;
  st.state = CameraState::kStreaming;
  st.camera.id = "Fake_1";
  st.settings.exposure.name = "ExposureTimeAbs";
  st.settings.exposure_time_us = 1000;
  StamperStats sp;
  sp.residual_rms_s = 25e-6;
  CameraHealth h = assess_camera(st, sp, 25.0, nullptr, nullptr);
  EXPECT_EQ(h.level, CameraHealth::kOk);
  EXPECT_EQ(value(h, "stamp_offset_residual_rms_us"), "25");
  EXPECT_EQ(value(h, "ExposureTimeAbs"), "1000");
  EXPECT_EQ(value(h, "frame_rate_hz"), "25");
  EXPECT_EQ(value(h, "temperature_c"), "n/a (no DeviceTemperature)");

  // A trigger without a frame since the last report: WARN, naming it.
  StamperStats later = sp;
  later.missed = 1;
  later.last_missed = {"plan-7"};
  h = assess_camera(st, later, 25.0, &st, &sp);
  EXPECT_EQ(h.level, CameraHealth::kWarn);
  EXPECT_NE(h.summary.find("plan-7"), std::string::npos) << h.summary;
  // ... and OK again at the next report if nothing more is missed.
  h = assess_camera(st, later, 25.0, &st, &later);
  EXPECT_EQ(h.level, CameraHealth::kOk);

  // Incomplete buffers since the last report: WARN.
  CameraStatus worse = st;
  worse.counters.incomplete = 2;
  h = assess_camera(worse, later, 25.0, &st, &later);
  EXPECT_EQ(h.level, CameraHealth::kWarn);

  // Lost: ERROR with the reason.
  CameraStatus lost = st;
  lost.state = CameraState::kLost;
  lost.reason = "camera lost: reading Width: timeout";
  h = assess_camera(lost, later, 0.0, &st, &later);
  EXPECT_EQ(h.level, CameraHealth::kError);
  EXPECT_EQ(h.summary, "camera lost: camera lost: reading Width: timeout");
}
