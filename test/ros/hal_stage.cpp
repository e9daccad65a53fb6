// rostest: the stage driver on LinuxCNC HAL (test/hal_stage.test: config/hal/sim.hal, 160
// steps/mm, T = 1 ms, POSIX non-realtime HAL on a loaded VM). Tolerances (stated):
//   executed (the stepgen's counts every tick, resampled): mean |error| <= 0.05 mm (a wrong lead,
//     shift or clock mapping shows here), every sample within 1 mm (a late servo tick lets the
//     stepgen run ahead by v x lateness: bursts of 10-15 ms were seen on the load-16 CI VM; the
//     tick-level bound from HAL's measured lateness is test_timing's HalBackend test), and at xf
//     within 1 step;
//   exposure: the trigger pin's rise and fall on the driver's clock within 5 ms of the plan's
//     window (the plan is shifted by < T onto a tick; late ticks add their lateness), the pulse
//     0.5 s +- (1 tick + 5 ms).
#include <actionlib/client/simple_action_client.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>

#include <cmath>
#include <mutex>
#include <vector>

#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/ros/conversions.hpp"

using namespace erfinv_stage;
using Client = actionlib::SimpleActionClient<ExecuteTrajectoryAction>;
using State = actionlib::SimpleClientGoalState;

namespace {

constexpr double kStep = 1.0 / 160.0;  // mm, config/hal/sim_drive.yaml

std::mutex m;
std::vector<sensor_msgs::JointState> joints;
std::vector<ExposureEvent> exposures;
std::vector<StageTrajectory> commanded;

void on_joint(const sensor_msgs::JointState::ConstPtr& j) {
  std::lock_guard<std::mutex> l(m);
  joints.push_back(*j);
}
void on_exposure(const ExposureEvent::ConstPtr& e) {
  std::lock_guard<std::mutex> l(m);
  exposures.push_back(*e);
}
void on_commanded(const StageTrajectory::ConstPtr& c) {
  std::lock_guard<std::mutex> l(m);
  commanded.push_back(*c);
}

CaptureRequest request(double x0, double length) {
  CaptureRequest r;
  r.profile.name = "erfinv";
  r.profile.tau = 0.5;
  r.profile.gamma = 3;
  r.profile.entry_speed = 40;
  r.x0 = x0;
  r.xf = x0 + length;
  r.x_eps = x0 + length / 2;
  r.limits.travel_min = 0;
  r.limits.travel_max = 120;
  r.limits.v_max = 250;
  r.limits.a_max = 20000;
  return r;
}

ExecuteTrajectoryGoal goal_for(const CapturePlan& plan, const std::string& id) {
  ExecuteTrajectoryGoal g;
  g.trajectory = to_msg(plan, 0.002, id);
  g.trajectory.header.frame_id = "stage_base";
  return g;
}

double last_position() {
  ros::Duration(0.2).sleep();
  std::lock_guard<std::mutex> l(m);
  return joints.empty() ? NAN : joints.back().position[0] * 1e3;
}

class HalStageTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    nh_ = new ros::NodeHandle;
    subs_.push_back(nh_->subscribe("joint_states", 1000, &on_joint));
    subs_.push_back(nh_->subscribe("stage_driver/exposure", 10, &on_exposure));
    subs_.push_back(nh_->subscribe("stage_driver/commanded", 10, &on_commanded));
    client_ = new Client("stage_driver/execute", true);
    // HAL loads first (several seconds on a loaded machine), then the driver connects.
    ASSERT_TRUE(client_->waitForServer(ros::Duration(90))) << "the HAL stage driver did not come up";
    ros::Duration(0.5).sleep();
  }
  static ros::NodeHandle* nh_;
  static std::vector<ros::Subscriber> subs_;
  static Client* client_;
};
ros::NodeHandle* HalStageTest::nh_ = nullptr;
std::vector<ros::Subscriber> HalStageTest::subs_;
Client* HalStageTest::client_ = nullptr;

}  // namespace

TEST_F(HalStageTest, ErfinvCaptureFollowsThePlanWithTheTriggerOnItsTick) {
  ASSERT_NEAR(last_position(), 0.0, 1e-9);
  const CapturePlan plan = plan_capture(request(0.0, 20.0));
  {
    std::lock_guard<std::mutex> l(m);
    exposures.clear();
    commanded.clear();
  }
  client_->sendGoal(goal_for(plan, "hal-1"));
  ASSERT_TRUE(client_->waitForResult(ros::Duration(30)));
  ASSERT_EQ(client_->getState(), State::SUCCEEDED) << client_->getState().getText();
  const auto res = client_->getResult();
  EXPECT_TRUE(res->success) << res->message;
  EXPECT_NE(res->message.find("HAL T 1 ms"), std::string::npos) << res->message;
  EXPECT_NEAR(res->final_position, 20.0, kStep + 1e-9);
  const StageTrajectory& ex = res->executed;
  ASSERT_GT(ex.t.size(), 100u);
  double sum = 0;
  for (std::size_t i = 0; i < ex.t.size(); ++i) {
    const double e = std::fabs(ex.x[i] - plan.move.state(ex.t[i]).x);
    sum += e;
    EXPECT_LE(e, 1.0) << "t = " << ex.t[i];
  }
  std::printf("executed vs plan: mean |error| %.4f mm over %zu samples; %s\n", sum / ex.t.size(),
              ex.t.size(), res->message.c_str());
  EXPECT_LE(sum / ex.t.size(), 0.05);
  EXPECT_NEAR(ex.x.back(), 20.0, kStep + 1e-9);
  ros::Duration(0.3).sleep();
  std::lock_guard<std::mutex> l(m);
  ASSERT_EQ(commanded.size(), 1u);
  ASSERT_EQ(exposures.size(), 1u);
  const ros::Time t_zero = res->executed.header.stamp;
  const ExposureEvent& ev = exposures[0];
  EXPECT_NEAR((ev.start - t_zero).toSec(), plan.exposure_start, 5e-3);
  EXPECT_NEAR((ev.end - t_zero).toSec(), plan.exposure_end, 5e-3);
  EXPECT_NEAR((ev.end - ev.start).toSec(), plan.exposure_end - plan.exposure_start, 1e-3 + 5e-3);
}

TEST_F(HalStageTest, CancelMidMoveRampsToRest) {
  const double x0 = last_position();
  ASSERT_TRUE(std::isfinite(x0));
  const CapturePlan plan = plan_capture(request(x0, 20.0));
  client_->sendGoal(goal_for(plan, "hal-cancel"));
  ros::Duration(0.5).sleep();
  ASSERT_EQ(client_->getState(), State::ACTIVE);
  client_->cancelGoal();
  ASSERT_TRUE(client_->waitForResult(ros::Duration(20)));
  EXPECT_EQ(client_->getState(), State::PREEMPTED) << client_->getState().toString();
  const auto res = client_->getResult();
  EXPECT_FALSE(res->success);
  EXPECT_GT(res->final_position, x0);
  EXPECT_LT(res->final_position, x0 + 20.0);
  // At rest where the result says.
  ros::Duration(0.5).sleep();
  EXPECT_NEAR(last_position(), res->final_position, 1e-9);
  std::lock_guard<std::mutex> l(m);
  EXPECT_EQ(joints.back().velocity[0], 0.0);
}
