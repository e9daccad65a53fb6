// rostest: the stage driver on LinuxCNC HAL (test/hal_stage.test: config/hal/sim.hal, 160
// steps/mm, T = 1 ms; POSIX HAL, which on a stock kernel is not real time). The erfinv capture
// is checked on HAL's own record (the driver's hal/tick_log: what the sampler saw every servo
// tick), not on the wall clock: a servo tick that runs late is late on the clock, not in the
// stream (hal_ticks.hpp). Stated bounds:
//   stream: every plan tick streamed x(t_k + lead) (1e-6 mm) on the grid t_k = t_0 + k T, t_0 the
//     plan's start shifted by less than T, and the exposure start on a tick (1e-6 s);
//   trigger: high exactly on the ticks of [exposure start, end), tau / T of them (+-1);
//   stepgen: its counts at every tick within 2 steps of x(t_k), plus 2 v L where tick k is L
//     late (following_allowance: the base-thread jitter of non-RT HAL), and at xf within 1 step;
//   clock: ~executed and ~exposure put tick k at t_k + its measured lateness (1 step, 1 us).
// The plan's wall-clock figures (executed against x(t), the exposure against the plan's
// window) are printed, not asserted: on non-RT HAL they hold the engine's lateness.
#include <actionlib/client/simple_action_client.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <vector>

#include "../unit/timing/hal_ticks.hpp"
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

CaptureRequest request(double x0, double length, double tau = 0.5) {
  CaptureRequest r;
  r.profile.name = "erfinv";
  r.profile.tau = tau;
  r.profile.gamma = 3;
  r.profile.entry_speed = 37;  // mm/s: puts the exposure start between ticks, so the shift is not 0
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
    // HAL loads first (several seconds on a loaded machine, or after another HAL session that
    // holds the lock), then the driver connects (hal/connect_timeout).
    up_ = client_->waitForServer(ros::Duration(330));
    ros::Duration(0.5).sleep();
  }
  // A failure in SetUpTestSuite only skips the tests (and rostest counted that a pass).
  void SetUp() override { ASSERT_TRUE(up_) << "the HAL stage driver did not come up"; }
  static bool up_;
  static ros::NodeHandle* nh_;
  static std::vector<ros::Subscriber> subs_;
  static Client* client_;
};
ros::NodeHandle* HalStageTest::nh_ = nullptr;
std::vector<ros::Subscriber> HalStageTest::subs_;
Client* HalStageTest::client_ = nullptr;
bool HalStageTest::up_ = false;

}  // namespace

// Samples (t ascending, x) joined linearly, at t (the last sample of a tie counts).
double joined_at(const std::vector<double>& ts, const std::vector<double>& xs, double t) {
  const auto it = std::upper_bound(ts.begin(), ts.end(), t);
  if (it == ts.begin()) return xs.front();
  if (it == ts.end()) return xs.back();
  const std::size_t i = static_cast<std::size_t>(it - ts.begin());
  const double w = (t - ts[i - 1]) / (ts[i] - ts[i - 1]);
  return xs[i - 1] + w * (xs[i] - xs[i - 1]);
}

TEST_F(HalStageTest, ErfinvCaptureFollowsThePlanWithTheTriggerOnItsTick) {
  ASSERT_NEAR(last_position(), 0.0, 1e-9);
  std::string log;
  ASSERT_TRUE(ros::param::get("stage_driver/hal/tick_log", log)) << "hal_stage.test sets hal/tick_log";
  double T = 0.001, lead_periods = 1.5;
  ros::param::get("stage_driver/hal/servo_period", T);
  ros::param::get("stage_driver/hal/position_lead_periods", lead_periods);
  std::remove(log.c_str());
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
  EXPECT_NEAR(ex.x.back(), 20.0, kStep + 1e-9);

  const std::vector<test::HalTick> ticks = test::read_hal_ticks_csv(log);
  std::remove(log.c_str());
  ASSERT_GT(ticks.size(), 100u) << "no tick record in " << log;
  const std::vector<double> late = test::cumulative_lateness(ticks, T);
  const std::vector<double> rel_late = test::relative_lateness(ticks, T);
  // The grid: tick 0 is the plan's start, shifted later by less than T.
  const double t0 = ticks.front().t, shift = plan.move.t_begin() - t0;
  EXPECT_EQ(ticks.front().stream_tick, 0);
  EXPECT_GE(shift, -1e-9);
  EXPECT_LT(shift, T);
  std::size_t plan_ticks = 0, high = 0, on_time = 0;
  long long rise = -1, expected_rise = -1;
  double stream_err = 0, follow_max = 0, follow_on_time = 0, late_max = 0, clock_err = 0;
  double wall_sum = 0;
  for (std::size_t k = 0; k < ticks.size(); ++k) {
    const test::HalTick& t = ticks[k];
    late_max = std::max(late_max, rel_late[k]);
    if (t.ramp) continue;
    ++plan_ticks;
    // Every plan tick plays once, in order, on the grid: a late tick is late on the clock only.
    EXPECT_EQ(t.stream_tick, static_cast<long long>(k)) << "tick " << k;
    EXPECT_NEAR(t.t, t0 + static_cast<double>(t.stream_tick) * T, 1e-9) << "tick " << k;
    // What the driver streamed: the plan at t_k + lead.
    const double e_stream = std::fabs(t.x_cmd - plan.move.state(t.t + lead_periods * T).x);
    stream_err = std::max(stream_err, e_stream);
    EXPECT_LE(e_stream, 1e-6) << "streamed x at tick " << k << " t " << t.t;
    // The trigger on the ticks of the window [start, end) (the tick at its end may round either way).
    const double h = T / 2;
    const bool inside = t.t >= plan.exposure_start - h && t.t < plan.exposure_end - 3 * h;
    const bool outside = t.t < plan.exposure_start - h || t.t >= plan.exposure_end + h;
    if (inside && expected_rise < 0) expected_rise = static_cast<long long>(k);
    if (inside) {
      EXPECT_TRUE(t.trigger) << "trigger low at tick " << k << " t " << t.t;
    }
    if (outside) {
      EXPECT_FALSE(t.trigger) << "trigger high at tick " << k << " t " << t.t;
    }
    if (t.trigger && rise < 0) rise = static_cast<long long>(k);
    high += t.trigger;
    // What the stepgen did with it.
    double L = 0;
    const double allowance = test::following_allowance(ticks, rel_late, plan.move, k, kStep, &L);
    const double e_follow = std::fabs(t.x - plan.move.state(t.t).x);
    follow_max = std::max(follow_max, e_follow);
    if (L < 200e-6) ++on_time, follow_on_time = std::max(follow_on_time, e_follow);
    EXPECT_LE(e_follow, allowance) << "stepgen at tick " << k << " t " << t.t << ", " << L * 1e3 << " ms late";
  }
  // The driver's clock: ~executed is the record with tick k at t_k + its lateness, joined
  // linearly and resampled (a 2.5 us difference is 1e-4 mm at 40 mm/s).
  std::vector<double> wall, xs;
  for (std::size_t k = 0; k < ticks.size(); ++k) wall.push_back(ticks[k].t + late[k]), xs.push_back(ticks[k].x);
  std::size_t compared = 0;
  for (std::size_t i = 0; i < ex.t.size(); ++i) {
    wall_sum += std::fabs(ex.x[i] - plan.move.state(ex.t[i]).x);
    if (ex.t[i] < wall.front() || ex.t[i] > wall.back()) continue;
    ++compared;
    const double e_clock = std::fabs(ex.x[i] - joined_at(wall, xs, ex.t[i]));
    clock_err = std::max(clock_err, e_clock);
    EXPECT_LE(e_clock, 1e-4) << "~executed at t " << ex.t[i];
  }
  EXPECT_GT(compared, plan_ticks / 2);
  // The exposure starts on a tick (the shift put it there), tau / T ticks long.
  ASSERT_GE(rise, 0) << "the trigger never rose";
  EXPECT_NEAR(ticks[static_cast<std::size_t>(rise)].t, plan.exposure_start, 1e-6);
  EXPECT_EQ(rise, expected_rise);
  EXPECT_NEAR(static_cast<double>(high), (plan.exposure_end - plan.exposure_start) / T, 1.0);

  ros::Duration(0.3).sleep();
  std::lock_guard<std::mutex> l(m);
  ASSERT_EQ(commanded.size(), 1u);
  ASSERT_EQ(exposures.size(), 1u);
  const ros::Time t_zero = res->executed.header.stamp;
  const ExposureEvent& ev = exposures[0];
  // ~exposure: the rise on its tick, at that tick's measured lateness (the driver's clock).
  const std::size_t r = static_cast<std::size_t>(rise), f = r + high;
  EXPECT_NEAR((ev.start - t_zero).toSec(), ticks[r].t + late[r], 1e-6);
  if (f < ticks.size()) {
    EXPECT_NEAR((ev.end - t_zero).toSec(), ticks[f].t + late[f], 1e-6);
  }
  std::printf("HAL tick record: %zu plan ticks (%zu ramp/hold), shift %.1f us; streamed x max error %.2g mm; "
              "trigger rise tick %lld (planned %lld), %zu ticks high (planned %.1f); stepgen following max %.4f mm "
              "= %.2f steps (%.2f steps on the %zu ticks under 200 us late); servo lateness max %.3f ms; "
              "~executed vs the record max %.2g mm. Wall clock (not asserted): executed vs plan mean %.4f mm, "
              "exposure start %+.3f ms, end %+.3f ms off the plan's window. %s\n",
              plan_ticks, ticks.size() - plan_ticks, shift * 1e6, stream_err, rise, expected_rise, high,
              (plan.exposure_end - plan.exposure_start) / T, follow_max, follow_max / kStep, follow_on_time / kStep, on_time, late_max * 1e3,
              clock_err, wall_sum / static_cast<double>(ex.t.size()), ((ev.start - t_zero).toSec() - plan.exposure_start) * 1e3,
              ((ev.end - t_zero).toSec() - plan.exposure_end) * 1e3, res->message.c_str());
}

TEST_F(HalStageTest, CancelMidMoveRampsToRest) {
  const double x0 = last_position();
  ASSERT_TRUE(std::isfinite(x0));
  std::string log;
  ASSERT_TRUE(ros::param::get("stage_driver/hal/tick_log", log));
  double T = 0.001, a_stop = 0;
  ros::param::get("stage_driver/hal/servo_period", T);
  if (!ros::param::get("stage_driver/stop_deceleration", a_stop) || a_stop == 0) {
    ASSERT_TRUE(ros::param::get("stage_driver/a_max", a_stop));
  }
  std::remove(log.c_str());
  // A long exposure (2 s): the cancel lands mid-move even when ROS messages lag on a loaded machine.
  const CapturePlan plan = plan_capture(request(x0, 20.0, 2.0));
  std::atomic<double> progress{0.0};
  client_->sendGoal(goal_for(plan, "hal-cancel"), Client::SimpleDoneCallback(), Client::SimpleActiveCallback(),
                    [&progress](const ExecuteTrajectoryFeedbackConstPtr& f) { progress.store(f->progress); });
  // Playing (feedback from the driver), then cancel.
  const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(30);
  while (progress.load() < 0.05 && ros::WallTime::now() < until) ros::WallDuration(0.01).sleep();
  ASSERT_GE(progress.load(), 0.05) << "no progress within 30 s: " << client_->getState().toString();
  // Feedback and the goal's status come on different topics: the feedback can come first.
  while (client_->getState() == State::PENDING && ros::WallTime::now() < until) ros::WallDuration(0.01).sleep();
  ASSERT_EQ(client_->getState(), State::ACTIVE) << client_->getState().toString();
  client_->cancelGoal();
  ASSERT_TRUE(client_->waitForResult(ros::Duration(20)));
  EXPECT_EQ(client_->getState(), State::PREEMPTED) << client_->getState().toString();
  const auto res = client_->getResult();
  EXPECT_FALSE(res->success);
  EXPECT_GT(res->final_position, x0);
  EXPECT_LT(res->final_position, x0 + 20.0);
  // At rest where the result says.
  // The commanded stop ramp (HAL's record: what the streamer put out) within the deceleration:
  // second differences / T^2, +1% for rounding; then the stepgen at rest on its last sample.
  const std::vector<test::HalTick> ticks = test::read_hal_ticks_csv(log);
  std::remove(log.c_str());
  std::size_t first_ramp = 0;
  while (first_ramp < ticks.size() && !ticks[first_ramp].ramp) ++first_ramp;
  ASSERT_GT(first_ramp, 10u) << "no plan ticks before the stop";
  ASSERT_LT(first_ramp + 20, ticks.size()) << "no stop ramp and rest in the tick record";
  double a_worst = 0;
  for (std::size_t k = first_ramp; k + 1 < ticks.size(); ++k) {
    if (!ticks[k].fresh || !ticks[k + 1].fresh) continue;
    a_worst = std::max(a_worst, std::fabs(ticks[k + 1].x_cmd - 2 * ticks[k].x_cmd + ticks[k - 1].x_cmd) / (T * T));
  }
  std::printf("cancel: stop ramp from tick %zu, commanded deceleration max %.0f mm/s^2 (limit %.0f); at rest at %.4f mm\n",
              first_ramp, a_worst, a_stop, ticks.back().x);
  EXPECT_LE(a_worst, 1.01 * a_stop);
  EXPECT_NEAR(ticks.back().x, ticks.back().x_cmd, kStep + 1e-9);
  EXPECT_NEAR(res->final_position, ticks.back().x, 1e-9);
  ros::Duration(0.5).sleep();
  EXPECT_NEAR(last_position(), res->final_position, 1e-9);
  std::lock_guard<std::mutex> l(m);
  EXPECT_EQ(joints.back().velocity[0], 0.0);
}
