#include <gtest/gtest.h>

#include <memory>

#include "erfinv_stage/timing/clock.hpp"
#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/timing/gpiod_drive.hpp"
#include "erfinv_stage/timing/step_executor.hpp"
#include "timing_test_util.hpp"

using namespace erfinv_stage;

namespace {

struct Written {
  int line;
  int value;
};

// Records every physical write, in order across lines.
class FakeLine : public GpioLine {
 public:
  FakeLine(int id, std::vector<Written>* log) : id_(id), log_(log) {}
  void set_value(int v) override { log_->push_back({id_, v}); }

 private:
  int id_;
  std::vector<Written>* log_;
};

GpiodDriveConfig wired(bool step_low, bool dir_low, bool trigger_wired) {
  GpiodDriveConfig c;
  c.lines[0] = {17, step_low};
  c.lines[1] = {27, dir_low};
  c.lines[2] = {22, true};
  c.lines[3] = {trigger_wired ? 23 : -1, false};
  return c;
}

std::array<std::unique_ptr<GpioLine>, kDriveLineCount> fakes(const GpiodDriveConfig& c,
                                                             std::vector<Written>* log) {
  std::array<std::unique_ptr<GpioLine>, kDriveLineCount> l;
  for (int i = 0; i < kDriveLineCount; ++i)
    if (c.lines[i].offset >= 0) l[i] = std::make_unique<FakeLine>(i, log);
  return l;
}

}  // namespace

TEST(GpiodDrive, ActiveLowInvertsThePhysicalLevel) {
  std::vector<Written> log;
  const GpiodDriveConfig c = wired(true, false, true);
  GpiodDrive g(c, fakes(c, &log));
  g.write(DriveLine::kStep, true, 0);
  g.write(DriveLine::kStep, false, 0);
  g.write(DriveLine::kDir, true, 0);
  g.write(DriveLine::kEnable, true, 0);
  g.write(DriveLine::kTrigger, true, 0);
  ASSERT_EQ(log.size(), 5u);
  EXPECT_EQ(log[0].value, 0);  // STEP active-low: active = 0 V
  EXPECT_EQ(log[1].value, 1);
  EXPECT_EQ(log[2].value, 1);  // DIR active-high
  EXPECT_EQ(log[3].line, 2);
  EXPECT_EQ(log[3].value, 0);  // ENABLE active-low
  EXPECT_EQ(log[4].value, 1);
}

TEST(GpiodDrive, UnwiredTriggerIsDroppedAndBadWiringRejected) {
  std::vector<Written> log;
  const GpiodDriveConfig c = wired(false, false, false);
  GpiodDrive g(c, fakes(c, &log));
  g.write(DriveLine::kTrigger, true, 0);
  EXPECT_TRUE(log.empty());
  GpiodDriveConfig dup = wired(false, false, true);
  dup.lines[3].offset = 17;  // same as STEP
  EXPECT_THROW(GpiodDrive(dup, fakes(dup, &log)), InvalidArgument);
  GpiodDriveConfig nostep = wired(false, false, true);
  nostep.lines[0].offset = -1;
  EXPECT_THROW(GpiodDrive(nostep, fakes(nostep, &log)), InvalidArgument);
}

// The executor's edge stream on the GPIO backend, in simulated time: the exact sequence of
// physical levels a scope on the pins would see.
TEST(GpiodDrive, ExecutorDrivesTheLinesInScheduleOrder) {
  std::vector<Written> log;
  const GpiodDriveConfig c = wired(true, false, true);
  GpiodDrive g(c, fakes(c, &log));
  DriveConfig d = test::fast_drive();
  d.direction_polarity = -1;
  const StepSchedule s = step_schedule_from_times(d, 0, 0, 0, 1, {1e-3, 2e-3, 3e-3, 4e-3},
                                                  {1, 1, -1, -1});
  SimulatedClock clock(0);
  StepExecutor ex(g, clock, ExecutorConfig{});
  const ExecutionResult r = ex.run(s, 0);
  ASSERT_TRUE(r.valid);
  // idle: STEP inactive (1, active-low), TRIGGER 0, DIR for +x with polarity -1 -> inactive 0;
  // then 2 steps (0,1), DIR -> 1, 2 steps.
  const std::vector<std::pair<int, int>> expect = {
      {0, 1}, {3, 0}, {1, 0}, {0, 0}, {0, 1}, {0, 0}, {0, 1}, {1, 1}, {0, 0}, {0, 1}, {0, 0}, {0, 1}};
  ASSERT_EQ(log.size(), expect.size());
  for (std::size_t i = 0; i < expect.size(); ++i) {
    EXPECT_EQ(log[i].line, expect[i].first) << i;
    EXPECT_EQ(log[i].value, expect[i].second) << i;
  }
}

TEST(GpiodDrive, MissingChipIsAClearBackendError) {
  try {
    GpiodDrive g(wired(false, false, true));
    FAIL() << "a GPIO chip exists here?";
  } catch (const BackendError& e) {
    EXPECT_NE(std::string(e.what()).find("gpiochip0"), std::string::npos) << e.what();
  }
}
