#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "erfinv_stage/timing/schedule_validation.hpp"
#include "erfinv_stage/timing/step_compression.hpp"
#include "timing_test_util.hpp"

using namespace erfinv_stage;

namespace {

// Decompression reproduces every step within the bound, in order, with the right direction,
// and never faster than the drive allows.
void expect_within_bound(const StepSchedule& s, const CompressionConfig& cfg) {
  const CompressedSchedule c = compress_steps(s, cfg);
  const DecompressedSteps d = decompress_steps(c);
  ASSERT_EQ(d.t.size(), s.size());
  EXPECT_LE(c.max_abs_error, cfg.max_error);
  const double min_ticks = std::floor(s.drive.min_step_interval() / cfg.tick + 1e-9);
  double worst = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    worst = std::max(worst, std::fabs(d.t[k] - s.t[k]));
    ASSERT_LE(std::fabs(d.t[k] - s.t[k]), cfg.max_error + 1e-12) << "step " << k;
    ASSERT_EQ(d.dir[k], s.dir[k]) << "step " << k;
    if (k > 0) {
      ASSERT_GE(d.ticks[k] - d.ticks[k - 1], min_ticks) << "step " << k;
    }
  }
  EXPECT_NEAR(worst, c.max_abs_error, 1e-12);
  std::size_t total = 0;
  for (const StepSegment& seg : c.segments) {
    total += seg.count;
    EXPECT_LE(seg.count, cfg.max_count);
  }
  EXPECT_EQ(total, s.size());
}

}  // namespace

TEST(StepCompression, ErfinvCaptureCompressesWithinOneMicrosecond) {
  const StepSchedule s = build_step_schedule(plan_capture(test::short_capture()), test::fast_drive());
  const CompressionConfig cfg;
  expect_within_bound(s, cfg);
  const CompressedSchedule c = compress_steps(s, cfg);
  // Smooth motion: many steps per queue_step message.
  EXPECT_GT(c.ratio(), 20.0) << c.segments.size() << " segments for " << c.steps << " steps";
  RecordProperty("compression_ratio", std::to_string(c.ratio()));
  std::printf("erfinv capture: %zu steps -> %zu segments (ratio %.1f), max error %.3f us\n",
              c.steps, c.segments.size(), c.ratio(), c.max_abs_error * 1e6);
}

TEST(StepCompression, TighterBoundGivesMoreSegments) {
  const StepSchedule s = build_step_schedule(plan_capture(test::short_capture()), test::fast_drive());
  CompressionConfig loose, tight;
  tight.max_error = 50e-9;
  expect_within_bound(s, tight);
  EXPECT_GT(compress_steps(s, tight).segments.size(), compress_steps(s, loose).segments.size());
}

// Property test: random rest-to-rest moves with reversals, random accelerations and speeds,
// random erfinv captures; every one decompresses within the bound.
TEST(StepCompression, RandomPlansStayWithinTheBound) {
  std::mt19937 rng(20261214);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const DriveConfig drive = test::fast_drive();
  for (int trial = 0; trial < 24; ++trial) {
    std::vector<std::shared_ptr<const TrajectorySegment>> segs;
    double t = u(rng), x = 0;
    const int moves = 1 + trial % 3;
    for (int m = 0; m < moves; ++m) {
      const double dist = (m % 2 ? -1 : 1) * (0.2 + 3.0 * u(rng));
      const double v = 5 + 150 * u(rng), a = 500 + 20000 * u(rng);
      auto part = test::trapezoid(t, x, dist, v, a);
      t = part.back()->t_end() + 0.002 * u(rng);
      x += dist;
      segs.insert(segs.end(), part.begin(), part.end());
      if (m + 1 < moves) {
        segs.push_back(std::make_shared<PolynomialSegment>(PolynomialSegment::rest(part.back()->t_end(), t - part.back()->t_end(), x)));
      }
    }
    const StepSchedule s = build_step_schedule(Trajectory(segs), drive, 0.0, 0);
    ASSERT_NO_THROW(validate_step_schedule(s)) << "trial " << trial;
    CompressionConfig cfg;
    cfg.max_error = (trial % 2) ? 1e-6 : 0.2e-6;
    SCOPED_TRACE("trial " + std::to_string(trial));
    expect_within_bound(s, cfg);
  }
  for (int trial = 0; trial < 4; ++trial) {
    CaptureRequest r = test::short_capture(30 + 60 * u(rng));
    r.profile.gamma = 1.5 + 2 * u(rng);
    const StepSchedule s = build_step_schedule(plan_capture(r), drive);
    SCOPED_TRACE("capture trial " + std::to_string(trial));
    expect_within_bound(s, CompressionConfig{});
  }
}

TEST(StepCompression, BadConfigIsRejected) {
  const StepSchedule s = step_schedule_from_times(test::fast_drive(), 0, 0, 0, 1, {1e-3}, {1});
  CompressionConfig c;
  c.max_error = 0.5e-9;
  EXPECT_THROW(compress_steps(s, c), InvalidArgument);
  c = CompressionConfig{};
  c.tick = 0;
  EXPECT_THROW(compress_steps(s, c), InvalidArgument);
}

// Fuzz finding (fuzz_step_schedule): a step at ~4e299 ticks (or a max_error of as many) reached
// Fitter::longest's double -> int64 cast, UB. Times and bounds beyond 2^53 ticks are refused,
// naming the time and the range; just inside it the schedule still compresses.
TEST(StepCompression, TicksBeyondTheStreamRangeAreRefused) {
  const DriveConfig d = test::fast_drive();
  for (const double t : {1e290, 1e7, -1e7}) {
    const StepSchedule s = step_schedule_from_times(d, 0, 0, 0, 1, {1e-3, t}, {1, 1});
    try {
      compress_steps(s);
      ADD_FAILURE() << "compressed a step at t = " << t;
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(e.parameter(), "step 1 time") << e.what();
      EXPECT_NE(std::string(e.what()).find("2^53 ticks"), std::string::npos) << e.what();
    }
  }
  const StepSchedule s = step_schedule_from_times(d, 0, 0, 0, 1, {1e-3, 2e-3}, {1, 1});
  CompressionConfig c;
  c.max_error = 1e290;
  EXPECT_THROW(compress_steps(s, c), InvalidArgument);
  c.max_error = 1e6;  // huge but inside 2^53 ns: one segment, no UB
  EXPECT_EQ(compress_steps(s, c).steps, 2u);
  const StepSchedule far = step_schedule_from_times(d, 0, 0, 0, 1e7, {1e-3, 9e6}, {1, 1});
  EXPECT_NEAR(static_cast<double>(decompress_steps(compress_steps(far)).ticks.back()), 9e15, 1e3);
}

// Fuzz finding (fuzz_step_schedule): a linear capture over a 6 um window steps twice a second;
// the one-sided search for the add doubled its step past INT64_MAX (UBSan: signed overflow).
TEST(StepCompression, ASlowCaptureKeepsTheAddSearchInRange) {
  CaptureRequest r;
  r.profile.name = "linear";
  r.profile.entry_speed = 0;
  r.profile.gamma = 0.0031885398047442814;
  r.xf = 120;
  r.x_eps = 60;
  const StepSchedule s = build_step_schedule(plan_capture(r), DriveConfig{});
  expect_within_bound(s, CompressionConfig{});
}
