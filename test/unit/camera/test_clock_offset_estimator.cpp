#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "erfinv_stage/camera/clock_offset_estimator.hpp"
#include "erfinv_stage/core/errors.hpp"

using namespace erfinv_stage;

namespace {
constexpr std::int64_t kS = 1000000000;
}

TEST(ClockOffsetEstimator, NoSampleNoMapping) {
  ClockOffsetEstimator e;
  EXPECT_FALSE(e.ready());
  EXPECT_THROW(e.to_host(0), std::logic_error);
  EXPECT_THROW(ClockOffsetEstimator(1), InvalidArgument);
}

// A camera clock 3.2 s behind the host, frames 10 ms +- 0.5 ms (uniform) late: the offset is
// the mean latency plus 3.2 s, and the residual is the jitter's RMS (0.5 / sqrt 3 ms).
TEST(ClockOffsetEstimator, ConstantOffsetWithJitter) {
  ClockOffsetEstimator e(200);
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::int64_t> jitter(-500000, 500000);
  const std::int64_t camera0 = 1234 * kS;
  for (int i = 0; i < 200; ++i) {
    const std::int64_t cam = camera0 + i * kS / 50;  // 50 fps, 4 s
    e.add(cam, cam + 3200 * kS / 1000 + 10 * kS / 1000 + jitter(rng));
  }
  EXPECT_NEAR(e.offset_s(), 3.210, 1e-4);
  EXPECT_NEAR(e.rate_ppm(), 0.0, 100.0);
  EXPECT_NEAR(e.residual_rms_s(), 0.5e-3 / std::sqrt(3.0), 0.05e-3);
  EXPECT_LE(e.residual_max_s(), 0.6e-3);
  const std::int64_t cam = camera0 + 5 * kS;
  EXPECT_NEAR(static_cast<double>(e.to_host(cam) - cam) * 1e-9, 3.210, 2e-4);
}

// A camera clock 50 ppm slow: the rate is fitted and the mapping follows it, exactly (no jitter).
TEST(ClockOffsetEstimator, Drift) {
  ClockOffsetEstimator e(64);
  const std::int64_t host0 = 1700000000LL * kS;
  for (int i = 0; i < 100; ++i) {
    const std::int64_t host = host0 + i * kS / 5;  // 20 s; the window of 64 spans 12.6 s
    const std::int64_t cam = static_cast<std::int64_t>(static_cast<double>(i * kS / 5) * (1 - 50e-6));
    e.add(cam, host);
  }
  EXPECT_NEAR(e.rate_ppm(), 50.0, 0.5);
  EXPECT_LT(e.residual_rms_s(), 1e-6);
  const std::int64_t cam = static_cast<std::int64_t>(static_cast<double>(21 * kS) * (1 - 50e-6));
  EXPECT_NEAR(static_cast<double>(e.to_host(cam) - (host0 + 21 * kS)) * 1e-9, 0.0, 2e-6);
}

// 64 frames at 25 Hz (2.5 s) arriving 4 ms +- 7 ms late, as the GigE fake's did on a loaded
// host: no rate is fitted (a fit would be jitter, not drift), the offset is the mean latency,
// and the newest frame maps within the jitter's mean error.
TEST(ClockOffsetEstimator, ShortSpanFitsNoRate) {
  ClockOffsetEstimator e(64);
  std::mt19937 rng(3);
  std::uniform_int_distribution<std::int64_t> jitter(-7000000, 7000000);
  std::int64_t sum = 0, cam = 0;
  for (int i = 0; i < 64; ++i) {
    cam = 50 * kS + i * kS / 25;
    const std::int64_t late = 4000000 + jitter(rng);
    sum += late;
    e.add(cam, cam + late);
  }
  EXPECT_EQ(e.rate_ppm(), 0.0);
  EXPECT_NEAR(e.offset_s(), static_cast<double>(sum) / 64 * 1e-9, 1e-9);
  EXPECT_NEAR(static_cast<double>(e.to_host(cam) - cam) * 1e-9, 4e-3, 7e-3 / std::sqrt(64.0) * 3);
}

// A camera that restarts its clock (reconnected): the fit starts again instead of averaging two
// clocks into a residual of seconds.
TEST(ClockOffsetEstimator, ResetOnJump) {
  ClockOffsetEstimator e(32, 1.0);
  for (int i = 0; i < 20; ++i) e.add(100 * kS + i * kS / 10, 500 * kS + i * kS / 10);
  EXPECT_EQ(e.resets(), 0u);
  e.add(5 * kS, 502 * kS + kS / 10);  // camera clock back near 0
  EXPECT_EQ(e.resets(), 1u);
  EXPECT_EQ(e.samples(), 1u);
  EXPECT_EQ(e.residual_rms_s(), 0.0);
  EXPECT_EQ(e.to_host(5 * kS), 502 * kS + kS / 10);
}

// The window forgets: a step of 0.5 s in the latency (below the reset threshold) leaves the
// residual once the old samples are out.
TEST(ClockOffsetEstimator, WindowForgets) {
  ClockOffsetEstimator e(10, 1.0);
  for (int i = 0; i < 10; ++i) e.add(i * kS / 100, i * kS / 100 + kS);
  for (int i = 10; i < 15; ++i) e.add(i * kS / 100, i * kS / 100 + kS + kS / 2);
  EXPECT_GT(e.residual_rms_s(), 0.1);
  for (int i = 15; i < 25; ++i) e.add(i * kS / 100, i * kS / 100 + kS + kS / 2);
  EXPECT_LT(e.residual_rms_s(), 1e-9);
  EXPECT_NEAR(e.offset_s(), 1.5, 1e-9);
}
