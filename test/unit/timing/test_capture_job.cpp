// CaptureJob: every check of a commanded capture names the value and the bound, and a good one
// becomes the schedule the executor plays (from the carriage's count, trigger on the window).
#include <gtest/gtest.h>

#include <cmath>

#include "erfinv_stage/timing/capture_job.hpp"
#include "timing_test_util.hpp"

using namespace erfinv_stage;
using test::throws_naming;

namespace {

struct Capture {
  CapturePlan plan = plan_capture(test::short_capture());
  std::vector<TrajectoryState> samples = plan.move.sample(0.002);
  StageSetup setup = test::stage_setup();
  StepGrid home = test::fast_drive().grid(0.0);  // the carriage at home, count 0
  std::shared_ptr<const CaptureJob> make() const { return CaptureJob::make("cap", samples, plan, setup, CarriagePosition(home)); }
};

}  // namespace

TEST(CaptureJob, GoodCaptureBecomesTheScheduleFromTheCarriage) {
  Capture c;
  const std::shared_ptr<const CaptureJob> job = c.make();
  EXPECT_EQ(job->id(), "cap");
  const StepSchedule& s = *job->schedule();
  EXPECT_EQ(s.count_begin, 0);
  EXPECT_DOUBLE_EQ(s.x_origin, 0.0);
  EXPECT_EQ(s.size(), static_cast<std::size_t>(std::llround(20.0 * c.setup.drive.steps_per_mm)));
  EXPECT_NEAR(s.position_end(), 20.0, 1e-12);
  ASSERT_TRUE(s.has_trigger);
  EXPECT_DOUBLE_EQ(s.trigger_rise, c.plan.exposure_start);
  EXPECT_DOUBLE_EQ(s.trigger_fall, c.plan.exposure_end);
  EXPECT_DOUBLE_EQ(job->exposure_window().x_eps, 10.0);
  EXPECT_DOUBLE_EQ(job->duration(), c.plan.move.t_end() - c.plan.move.t_begin());
}

TEST(CaptureJob, CarriageAwayFromHomeCountsOnFromItsCount) {
  Capture c;
  const CarriagePosition carriage(c.setup.drive.grid(-3.0), 2400);  // -3 + 2400 / 800 = 0 mm
  const auto job = CaptureJob::make("cap", c.samples, c.plan, c.setup, carriage);
  EXPECT_EQ(job->schedule()->count_begin, 2400);
  EXPECT_DOUBLE_EQ(job->schedule()->x_origin, -3.0);
  EXPECT_EQ(job->schedule()->count.back(), 2400 + 16000);
}

TEST(CaptureJob, BadSamplesAreNamed) {
  Capture c;
  c.samples.resize(1);
  EXPECT_TRUE(throws_naming([&] { c.make(); }, {"trajectory samples = 1", "must be >= 2"}));
  c = Capture{};
  c.samples[10].x = NAN;
  EXPECT_TRUE(throws_naming([&] { c.make(); }, {"trajectory x[10] = nan", "finite"}));
  c = Capture{};
  c.samples[7].a = INFINITY;
  EXPECT_TRUE(throws_naming([&] { c.make(); }, {"trajectory a[7] = inf", "finite"}));
  c = Capture{};
  std::swap(c.samples[5].t, c.samples[6].t);
  EXPECT_TRUE(throws_naming([&] { c.make(); }, {"trajectory t[6]", "increase strictly", "t[5] = 0.012"}));
  c = Capture{};
  c.setup.limits.travel_max = 15;
  EXPECT_TRUE(throws_naming([&] { c.make(); }, {"(soft travel limit)", "within [0, 15]"}));
}

TEST(CaptureJob, SamplesThatAreNotThePlanAreNamed) {
  Capture c;
  c.samples[40].x += 0.01;
  EXPECT_TRUE(throws_naming([&] { c.make(); }, {"trajectory x[40]", "disagrees", "tolerance 1e-06 mm"}));
  c = Capture{};
  c.samples.push_back({c.samples.back().t + 0.5, 20.0, 0, 0});
  EXPECT_TRUE(throws_naming([&] { c.make(); }, {"time span end", "within the rebuilt plan's ["}));
  c = Capture{};
  CaptureRequest r = test::short_capture();
  r.paper_timing = true;
  c.plan = plan_capture(r);
  EXPECT_TRUE(throws_naming([&] { c.make(); }, {"paper_timing", "not executable"}));
}

TEST(CaptureJob, TheStagesOwnLimitsAreNamed) {
  Capture c;
  // Samples of the first half only (within 0 .. 12 mm): the plan's end is what breaks the travel.
  c.samples.resize(c.samples.size() / 2);
  c.setup.limits.travel_max = 19;
  EXPECT_TRUE(throws_naming([&] { c.make(); }, {"plan end xf (soft travel limit) = 20", "within [0, 19]"}));
  c = Capture{};
  c.setup.limits.v_max = c.plan.peak_speed * 0.9;
  EXPECT_TRUE(throws_naming([&] { c.make(); },
                            {"plan peak speed (stage v_max) = " + number(c.plan.peak_speed), "must be <="}));
  c = Capture{};
  c.setup.limits.a_max = c.plan.peak_accel * 0.9;
  EXPECT_TRUE(throws_naming([&] { c.make(); },
                            {"plan peak acceleration (stage a_max) = " + number(c.plan.peak_accel), "must be <="}));
}

TEST(CaptureJob, StartAwayFromTheCarriageIsNamed) {
  Capture c;
  const CarriagePosition at_one(c.setup.drive.grid(0.0), 800);  // 1 mm
  EXPECT_TRUE(throws_naming([&] { CaptureJob::make("cap", c.samples, c.plan, c.setup, at_one); },
                            {"plan start x0 = 0", "carriage's position 1 mm", "half a step"}));
  // Within half a step (1/1600 mm) is the carriage's position.
  const CarriagePosition near(StepGrid{0.0004, 800});
  EXPECT_NO_THROW(CaptureJob::make("cap", c.samples, c.plan, c.setup, near));
  const CarriagePosition off(StepGrid{0.0007, 800});
  EXPECT_THROW(CaptureJob::make("cap", c.samples, c.plan, c.setup, off), InvalidArgument);
  const CarriagePosition other_grid(StepGrid{0.0, 160});
  EXPECT_TRUE(throws_naming([&] { CaptureJob::make("cap", c.samples, c.plan, c.setup, other_grid); },
                            {"carriage steps_per_mm = 160", "drive's steps_per_mm 800"}));
}

TEST(CaptureJob, TooFastForTheDriveNamesTheDrivesTopSpeed) {
  Capture c;
  c.setup.drive.max_step_rate = 30.0 * c.setup.drive.steps_per_mm;  // 30 mm/s < v_e = 50
  const CarriagePosition carriage(c.setup.drive.grid(0.0));
  EXPECT_TRUE(throws_naming([&] { CaptureJob::make("cap", c.samples, c.plan, c.setup, carriage); },
                            {"speed", "the drive allows at most 30 mm/s"}));
}
