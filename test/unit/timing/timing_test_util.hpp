// Small builders shared by the timing tests.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/timing/drive_config.hpp"
#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/polynomial_segment.hpp"
#include "erfinv_stage/core/trajectory.hpp"
#include "erfinv_stage/timing/stage_job.hpp"

namespace erfinv_stage {
namespace test {

// 800 steps/mm (200 x 16 / 4 mm), fast enough for the plans below.
inline DriveConfig fast_drive() {
  DriveConfig d = DriveConfig::from_motor(200, 16, 4);
  d.max_step_rate = 200000;
  d.min_pulse_width = 1e-6;
  d.step_pulse_width = 2e-6;
  d.dir_setup = 5e-6;
  d.dir_hold = 5e-6;
  return d;
}

// Rest-to-rest move over `distance` (signed) with constant acceleration a, cruise at v.
inline std::vector<std::shared_ptr<const TrajectorySegment>> trapezoid(double t0, double x0,
                                                                      double distance, double v,
                                                                      double a) {
  const double s = distance > 0 ? 1.0 : -1.0;
  const double L = std::abs(distance);
  double t_acc = v / a, d_acc = 0.5 * a * t_acc * t_acc;
  if (2 * d_acc > L) {
    t_acc = std::sqrt(L / a);
    d_acc = L / 2;
    v = a * t_acc;
  }
  const double t_cruise = (L - 2 * d_acc) / v;
  std::vector<std::shared_ptr<const TrajectorySegment>> out;
  double t = t0, x = x0;
  out.push_back(std::make_shared<PolynomialSegment>(t, t_acc, x, 0.0, s * a));
  t += t_acc;
  x += s * d_acc;
  if (t_cruise > 0) {
    out.push_back(std::make_shared<PolynomialSegment>(t, t_cruise, x, s * v, 0.0));
    t += t_cruise;
    x += s * v * t_cruise;
  }
  out.push_back(std::make_shared<PolynomialSegment>(t, t_acc, x, s * v, -s * a));
  return out;
}

// The lab's short capture: 0 .. 20 mm, erfinv window at 10 mm, gamma 3, v_e 50 mm/s.
inline CaptureRequest short_capture(double v_e = 50.0) {
  CaptureRequest r;
  r.profile.name = "erfinv";
  r.profile.tau = 0.5;
  r.profile.gamma = 3.0;
  r.profile.entry_speed = v_e;
  r.x0 = 0;
  r.xf = 20;
  r.x_eps = 10;
  r.limits.travel_min = 0;
  r.limits.travel_max = 120;
  r.limits.v_max = 250;
  r.limits.a_max = 20000;
  return r;
}

// What the driver checks jobs against in these tests: short_capture's stage (0 .. 120 mm,
// v_max 250, a_max 20000) and fast_drive().
inline StageSetup stage_setup() {
  StageSetup s;
  s.limits = short_capture().limits;
  s.drive = fast_drive();
  s.positioning_speed = 50;
  s.positioning_accel = 500;
  return s;
}

// f() throws InvalidArgument whose message holds every needle (the value, the bound...).
template <typename F>
::testing::AssertionResult throws_naming(F f, std::initializer_list<std::string> needles) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    for (const std::string& n : needles)
      if (what.find(n) == std::string::npos)
        return ::testing::AssertionFailure() << "'" << what << "' does not name '" << n << "'";
    return ::testing::AssertionSuccess() << what;
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw another error: " << e.what();
  }
  return ::testing::AssertionFailure() << "did not throw";
}

}  // namespace test
}  // namespace erfinv_stage
