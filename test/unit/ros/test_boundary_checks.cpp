// issue 13: what comes off the wire is checked before anything uses it -- the one checked
// ros::Time / ros::Duration conversion, trajectory and exposure messages, a capture goal's
// bounds and save_dir -- and a callback that still throws is contained (guarded).
#include <gtest/gtest.h>

#include <boost/make_shared.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/experiment/save_dir.hpp"
#include "erfinv_stage/ros/capture_action.hpp"
#include "erfinv_stage/ros/conversions.hpp"
#include "erfinv_stage/ros/guarded.hpp"
#include "erfinv_stage/ros/ros_time.hpp"
#include "../../ros/issue_13_messages.hpp"

namespace erfinv_stage {
namespace {

template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "";
}

TEST(RosTime, ValuesBeyondRosRangeAreRefusedNamingValueAndBound) {
  EXPECT_DOUBLE_EQ(to_ros_duration(1.5, "d").toSec(), 1.5);
  const std::string e = error_of([] { to_ros_duration(1e300, "trajectory t"); });
  EXPECT_NE(e.find("trajectory t = 1e+300"), std::string::npos) << e;
  EXPECT_NE(e.find("2147483647"), std::string::npos) << e;
  EXPECT_NE(error_of([] { to_ros_duration(NAN, "d"); }), "");
  const ros::Time base(100, 0);
  EXPECT_EQ(ros_time_at(base, 0.25, "t"), ros::Time(100, 250000000));
  EXPECT_NE(error_of([&] { ros_time_at(base, -101, "t"); }).find("outside ros::Time"), std::string::npos);
  EXPECT_NE(error_of([&] { ros_time_at(base, 1e10, "t"); }).find("4294967295"), std::string::npos);
  // The difference of two valid times never throws (roscpp's does beyond 68 years).
  EXPECT_NEAR(seconds_between(ros::Time(4000000000u, 0), ros::Time(1, 0)), 3999999999.0, 1e-3);
  EXPECT_NEAR(seconds_between(ros::Time(1, 0), ros::Time(4000000000u, 0)), -3999999999.0, 1e-3);
}

TEST(BoundaryChecks, TheIssuesTrajectoryIsRefusedBeforeUse) {
  const std::string e = error_of([] { validate_trajectory_msg(test::issue_13_trajectory()); });
  EXPECT_NE(e.find("1e+300"), std::string::npos) << e;
  // ...and the conversions that used to throw the raw "out of dual 32-bit range" name the field.
  const std::string p = error_of([] { to_path({0.0, 1e300}, {0.0, 0.0}, "f", ros::Time(1, 0)); });
  EXPECT_NE(p.find("path t = 1e+300"), std::string::npos) << p;
  StageTrajectory ok = test::issue_13_trajectory();
  ok.t = {0.0, 1.0};
  ok.x = {0.0, 1.0};
  ok.exposure_end = 0.5;
  EXPECT_NO_THROW(validate_trajectory_msg(ok));
  ok.header.stamp = ros::Time(4294967295u, 0);  // + 1 s is past ros::Time's end
  EXPECT_NE(error_of([&] { validate_trajectory_msg(ok); }), "");
  StageTrajectory short_x = test::issue_13_trajectory();
  short_x.x = {0.0};
  EXPECT_NE(error_of([&] { validate_trajectory_msg(short_x); }), "");
  ExposureEvent ev;
  ev.start = ros::Time(10, 0);
  ev.end = ros::Time(9, 0);
  EXPECT_NE(error_of([&] { validate_exposure_msg(ev); }).find("exposure end"), std::string::npos);
}

TEST(BoundaryChecks, GuardedContainsWhatACallbackThrows) {
  ros::Time::init();  // the throttled log reads ros::Time
  EXPECT_TRUE(guarded("ok", [] {}));
  EXPECT_FALSE(guarded("cb", [] { throw std::runtime_error("Duration is out of dual 32-bit range"); }));
  EXPECT_FALSE(guarded("cb", [] { throw 42; }));
  int calls = 0;
  auto cb = guarded_callback<StageTrajectory>("t", [&](const StageTrajectory::ConstPtr& m) {
    ++calls;
    validate_trajectory_msg(*m);
  });
  cb(boost::make_shared<const StageTrajectory>(test::issue_13_trajectory()));  // must not throw
  EXPECT_EQ(calls, 1);
}

class SaveDir : public ::testing::Test {
 protected:
  void SetUp() override {
    base_ = std::filesystem::temp_directory_path() / ("erfinv_save_dir_" + std::to_string(::getpid()));
    std::filesystem::create_directories(base_ / "root" / "inside");
    std::filesystem::create_directories(base_ / "outside");
    std::filesystem::create_directory_symlink(base_ / "outside", base_ / "root" / "escape");
    root_ = (base_ / "root").string();
  }
  void TearDown() override { std::filesystem::remove_all(base_); }
  std::filesystem::path base_;
  std::string root_;
};

TEST_F(SaveDir, ConfinedToTheRoot) {
  const auto root = std::filesystem::weakly_canonical(root_);
  EXPECT_EQ(confine_save_dir(root_, "run1/erfinv"), root / "run1" / "erfinv");
  EXPECT_EQ(confine_save_dir(root_, (root / "inside" / "x").string()), root / "inside" / "x");
  for (const std::string& bad : std::vector<std::string>{"../outside", "a/../../outside", "/etc", "/tmp",
                                (base_ / "outside").string(), "escape", "escape/deeper"}) {
    const std::string e = error_of([&] { confine_save_dir(root_, bad); });
    EXPECT_NE(e.find("save_dir = '" + bad + "'"), std::string::npos) << bad << ": " << e;
  }
  EXPECT_NE(error_of([&] { confine_save_dir("", "x"); }).find("save_root"), std::string::npos);
}

TEST_F(SaveDir, ACaptureGoalOutOfBoundsIsRejectedWithTheReason) {
  const RestoreOptions defaults;
  CaptureGoal goal;
  EXPECT_EQ(capture_goal_problem(goal, defaults, root_), "");
  goal.iterations = 1000000;  // issue 13: accepted, deblurred for > 100 s, ignored cancel
  const std::string e = capture_goal_problem(goal, defaults, root_);
  EXPECT_NE(e.find("iterations = 1000000"), std::string::npos) << e;
  EXPECT_NE(e.find("2000"), std::string::npos) << e;
  goal.iterations = 0;
  goal.save_dir = "/etc";
  EXPECT_NE(capture_goal_problem(goal, defaults, root_).find("save_root"), std::string::npos);
  goal.save_dir = "inside";
  EXPECT_EQ(capture_goal_problem(goal, defaults, root_), "");
}

}  // namespace
}  // namespace erfinv_stage
