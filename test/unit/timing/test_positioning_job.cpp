// PositioningJob: rest to rest from the carriage, no trigger, "already there" within half a
// step, and every refusal names the value and the bound.
#include <gtest/gtest.h>

#include "erfinv_stage/timing/positioning_job.hpp"
#include "timing_test_util.hpp"

using namespace erfinv_stage;
using test::throws_naming;

TEST(PositioningJob, MovesFromTheCarriageToTheTargetWithoutTrigger) {
  const StageSetup setup = test::stage_setup();
  const CarriagePosition carriage(setup.drive.grid(2.0), 800);  // at 3 mm
  const auto job = PositioningJob::make(10.0, 0.0, setup, carriage);
  ASSERT_TRUE(job);
  EXPECT_EQ(job->id(), "move_to 10 mm");
  EXPECT_DOUBLE_EQ(job->target(), 10.0);
  const StepSchedule& s = *job->schedule();
  EXPECT_FALSE(s.has_trigger);
  EXPECT_EQ(s.count_begin, 800);
  EXPECT_NEAR(s.position_end(), 10.0, 1e-12);
  EXPECT_EQ(s.size(), 7u * 800u);
  // speed 0: the setup's positioning speed; rest to rest.
  EXPECT_NEAR(job->move().peak_speed(), 50.0, 1e-9);
  EXPECT_NEAR(job->move().state(job->move().t_end()).v, 0.0, 1e-12);
  // And back down, at a given speed.
  const auto back = PositioningJob::make(0.5, 20.0, setup, carriage);
  ASSERT_TRUE(back);
  EXPECT_NEAR(back->move().peak_speed(), 20.0, 1e-9);
  EXPECT_EQ(back->schedule()->dir.front(), -1);
  EXPECT_NEAR(back->schedule()->position_end(), 0.5, 1e-12);
}

TEST(PositioningJob, AlreadyThereWithinHalfAStep) {
  const StageSetup setup = test::stage_setup();
  const CarriagePosition carriage(setup.drive.grid(0.0), 800);  // 1 mm; half a step = 1/1600 mm
  EXPECT_FALSE(PositioningJob::make(1.0, 0.0, setup, carriage));
  EXPECT_FALSE(PositioningJob::make(1.0 + 0.0006, 0.0, setup, carriage));
  EXPECT_TRUE(PositioningJob::make(1.0 + 0.0007, 0.0, setup, carriage));
}

TEST(PositioningJob, RefusalsNameTheValueAndTheBound) {
  StageSetup setup = test::stage_setup();
  const CarriagePosition carriage(setup.drive.grid(0.0));
  EXPECT_TRUE(throws_naming([&] { PositioningJob::make(NAN, 0.0, setup, carriage); },
                            {"move_to position = nan", "finite"}));
  EXPECT_TRUE(throws_naming([&] { PositioningJob::make(5.0, -1.0, setup, carriage); },
                            {"move_to speed = -1", "must be >= 0"}));
  EXPECT_TRUE(throws_naming([&] { PositioningJob::make(5.0, 300.0, setup, carriage); },
                            {"move_to speed (stage v_max) = 300", "must be <= 250"}));
  EXPECT_TRUE(throws_naming([&] { PositioningJob::make(121.0, 0.0, setup, carriage); },
                            {"move_to position (soft travel limit) = 121", "within [0, 120]"}));
  setup.drive.max_step_rate = 40.0 * setup.drive.steps_per_mm;  // 40 mm/s < positioning 50
  const CarriagePosition slow(setup.drive.grid(0.0));
  EXPECT_TRUE(throws_naming([&] { PositioningJob::make(20.0, 0.0, setup, slow); },
                            {"speed", "the drive allows at most 40 mm/s"}));
}
