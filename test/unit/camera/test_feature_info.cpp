#include <gtest/gtest.h>

#include "erfinv_stage/camera/camera_config.hpp"
#include "erfinv_stage/camera/feature_info.hpp"
#include "erfinv_stage/core/errors.hpp"

using namespace erfinv_stage;

namespace {

FeatureInfo pixel_format() {
  FeatureInfo f;
  f.name = "PixelFormat";
  f.kind = FeatureInfo::Kind::kEnumeration;
  f.writable = true;
  f.entries = {"Mono8", "Mono16"};
  return f;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(FeatureInfo, RefusedEnumerationNamesFeatureValueAndAllowed) {
  EXPECT_NO_THROW(check_enumeration(pixel_format(), "Mono16"));
  EXPECT_EQ(message_of([] { check_enumeration(pixel_format(), "Mono12"); }),
            "camera feature PixelFormat = 'Mono12' is invalid: the camera allows one of Mono8, Mono16");
}

TEST(FeatureInfo, MissingAndReadOnly) {
  FeatureInfo none;
  none.name = "ExposureMode";
  EXPECT_EQ(message_of([&] { check_enumeration(none, "TriggerWidth"); }),
            "camera feature ExposureMode = 'TriggerWidth' is invalid: the camera has no feature "
            "ExposureMode");
  FeatureInfo ro = pixel_format();
  ro.writable = false;
  EXPECT_NE(message_of([&] { check_enumeration(ro, "Mono8"); }).find("not writable now"),
            std::string::npos);
}

TEST(FeatureInfo, IntegerRangeAndIncrement) {
  FeatureInfo w;
  w.name = "Width";
  w.kind = FeatureInfo::Kind::kInteger;
  w.writable = true;
  w.min = 16;
  w.max = 1936;
  w.increment = 16;
  EXPECT_NO_THROW(check_integer(w, 320));
  EXPECT_EQ(message_of([&] { check_integer(w, 4000); }),
            "camera feature Width = 4000 is invalid: the camera allows [16, 1936] in steps of 16");
  try {
    check_integer(w, 330);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.nearest_feasible(), 336);
  }
}

TEST(FeatureInfo, FloatAndNumber) {
  FeatureInfo e;
  e.name = "ExposureTimeAbs";
  e.kind = FeatureInfo::Kind::kFloat;
  e.writable = true;
  e.min = 10;
  e.max = 1e7;
  e.unit = "us";
  EXPECT_NO_THROW(check_number(e, 5000));
  EXPECT_EQ(message_of([&] { check_number(e, 2); }),
            "camera feature ExposureTimeAbs = 2 is invalid: the camera allows [10, 10000000] us");
  EXPECT_THROW(check_number(e, NAN), InvalidArgument);
  FeatureInfo g;
  g.name = "GainRaw";
  g.kind = FeatureInfo::Kind::kInteger;
  g.writable = true;
  g.min = 0;
  g.max = 10;
  g.increment = 1;
  EXPECT_NO_THROW(check_number(g, 3));
  EXPECT_NE(message_of([&] { check_number(g, 2.5); }).find("is an integer"), std::string::npos);
  EXPECT_THROW(check_float(g, 3), InvalidArgument);  // a float check on an integer feature
}

TEST(CameraConfig, Validate) {
  CameraConfig c;
  EXPECT_NO_THROW(validate(c));
  c.pixel_format = "Mono10";
  EXPECT_EQ(message_of([&] { validate(c); }),
            "pixel_format = 'Mono10' is invalid: must be one of Mono8, Mono12, Mono16");
  c = CameraConfig{};
  c.exposure_mode = "Auto";
  EXPECT_THROW(validate(c), InvalidArgument);
  c = CameraConfig{};
  c.exposure_time_us = -5;
  EXPECT_THROW(validate(c), InvalidArgument);
  c = CameraConfig{};
  c.buffer_count = 1;
  EXPECT_THROW(validate(c), InvalidArgument);
  c = CameraConfig{};
  c.trigger_source = "";
  EXPECT_THROW(validate(c), InvalidArgument);
}
