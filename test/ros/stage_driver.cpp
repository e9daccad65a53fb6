// rostest: the stage driver on the mock STR4 in real time (test/stage_driver.test).
// Tolerances (stated, for a loaded 2-core VM without PREEMPT_RT):
//   joint_states: |x - plan(stamp)| <= 0.5 mm (the commanded count at publish time; at 50 mm/s
//     that allows 10 ms of timer + scheduling delay);
//   exposure stamps: |stamp - mapped plan time| <= 5 ms (they are the trigger edges' actual
//     times; lateness is the only error), x at the edges within 0.1 mm of x_eps -+ gamma;
//   executed (mock ground truth) ends within 1e-6 mm of xf.
#include "erfinv_stage/ros/conversions.hpp"

#include <actionlib/client/simple_action_client.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>

#include <algorithm>
#include <iostream>
#include <cmath>
#include <mutex>
#include <vector>

#include "erfinv_stage/core/capture_planner.hpp"

using namespace erfinv_stage;
using Client = actionlib::SimpleActionClient<ExecuteTrajectoryAction>;
using State = actionlib::SimpleClientGoalState;

namespace {

struct Recorder {
  std::mutex m;
  std::vector<sensor_msgs::JointState> joints;
  std::vector<ExposureEvent> exposures;
  std::vector<StageTrajectory> commanded, executed;
  std::vector<EdgeLateness> lateness;
  // The mid-move messages, each with its arrival (wall time)
  std::vector<std::pair<ros::WallTime, PSF>> psfs;
  std::vector<std::pair<ros::WallTime, StageTrajectory>> exposed_executed, slices, ground_truth;
  std::vector<ros::WallTime> exposure_arrivals;
  void clear() {
    std::lock_guard<std::mutex> l(m);
    joints.clear();
    exposures.clear();
    commanded.clear();
    executed.clear();
    lateness.clear();
    psfs.clear();
    exposed_executed.clear();
    slices.clear();
    ground_truth.clear();
    exposure_arrivals.clear();
  }
};

Recorder rec;

void on_joint(const sensor_msgs::JointState::ConstPtr& m) {
  std::lock_guard<std::mutex> l(rec.m);
  rec.joints.push_back(*m);
}
void on_exposure(const ExposureEvent::ConstPtr& m) {
  std::lock_guard<std::mutex> l(rec.m);
  rec.exposures.push_back(*m);
  rec.exposure_arrivals.push_back(ros::WallTime::now());
}
void on_psf(const PSF::ConstPtr& m) {
  std::lock_guard<std::mutex> l(rec.m);
  rec.psfs.emplace_back(ros::WallTime::now(), *m);
}
void on_exposed_executed(const StageTrajectory::ConstPtr& m) {
  std::lock_guard<std::mutex> l(rec.m);
  rec.exposed_executed.emplace_back(ros::WallTime::now(), *m);
}
void on_slice(const StageTrajectory::ConstPtr& m) {
  std::lock_guard<std::mutex> l(rec.m);
  rec.slices.emplace_back(ros::WallTime::now(), *m);
}
void on_ground_truth(const StageTrajectory::ConstPtr& m) {
  std::lock_guard<std::mutex> l(rec.m);
  rec.ground_truth.emplace_back(ros::WallTime::now(), *m);
}
void on_commanded(const StageTrajectory::ConstPtr& m) {
  std::lock_guard<std::mutex> l(rec.m);
  rec.commanded.push_back(*m);
}
void on_executed(const StageTrajectory::ConstPtr& m) {
  std::lock_guard<std::mutex> l(rec.m);
  rec.executed.push_back(*m);
}

void on_lateness(const EdgeLateness::ConstPtr& m) {
  std::lock_guard<std::mutex> l(rec.m);
  rec.lateness.push_back(*m);
}

CaptureRequest request(double x0, double length, double v_e = 40, double gamma = 3) {
  CaptureRequest r;
  r.profile.name = "erfinv";
  r.profile.tau = 0.5;
  r.profile.gamma = gamma;
  r.profile.entry_speed = v_e;
  r.x0 = x0;
  r.xf = x0 + length;
  r.x_eps = x0 + length / 2;
  r.limits.travel_min = 0;
  r.limits.travel_max = 200;  // the message's limits; the driver enforces its own (0 .. 120)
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

double current_position() {
  ros::Duration(0.1).sleep();
  std::lock_guard<std::mutex> l(rec.m);
  return rec.joints.empty() ? NAN : rec.joints.back().position[0] * 1e3;
}

class StageDriverTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    nh_ = new ros::NodeHandle;
    subs_.push_back(nh_->subscribe("joint_states", 1000, &on_joint));
    subs_.push_back(nh_->subscribe("stage_driver/exposure", 10, &on_exposure));
    subs_.push_back(nh_->subscribe("stage_driver/commanded", 10, &on_commanded));
    subs_.push_back(nh_->subscribe("stage_driver/executed", 10, &on_executed));
    subs_.push_back(nh_->subscribe("stage_driver/lateness", 10, &on_lateness));
    subs_.push_back(nh_->subscribe("stage_driver/psf", 10, &on_psf));
    subs_.push_back(nh_->subscribe("stage_driver/exposed_executed", 10, &on_exposed_executed));
    subs_.push_back(nh_->subscribe("stage_driver/ground_truth_slice", 2000, &on_slice));
    subs_.push_back(nh_->subscribe("stage_driver/ground_truth", 10, &on_ground_truth));
    a_ = new Client("stage_driver/execute", true);
    b_ = new Client("stage_driver/execute", true);
    ASSERT_TRUE(a_->waitForServer(ros::Duration(30)));
    ASSERT_TRUE(b_->waitForServer(ros::Duration(30)));
    ros::Duration(0.5).sleep();  // joint states flowing
  }
  static ros::NodeHandle* nh_;
  static std::vector<ros::Subscriber> subs_;
  static Client* a_;
  static Client* b_;
};
ros::NodeHandle* StageDriverTest::nh_ = nullptr;
std::vector<ros::Subscriber> StageDriverTest::subs_;
Client* StageDriverTest::a_ = nullptr;
Client* StageDriverTest::b_ = nullptr;

void expect_rejected_and_still(Client& c, const ExecuteTrajectoryGoal& g, const std::string& needle) {
  const double before = current_position();
  rec.clear();
  c.sendGoal(g);
  ASSERT_TRUE(c.waitForResult(ros::Duration(10)));
  EXPECT_EQ(c.getState(), State::REJECTED) << c.getState().toString();
  const auto res = c.getResult();
  EXPECT_FALSE(res->success);
  EXPECT_NE(res->message.find(needle), std::string::npos) << res->message;
  ros::Duration(0.3).sleep();
  EXPECT_NEAR(current_position(), before, 1e-9);
  std::lock_guard<std::mutex> l(rec.m);
  EXPECT_TRUE(rec.commanded.empty());
  for (const auto& j : rec.joints) EXPECT_EQ(j.velocity[0], 0.0);
}

}  // namespace

// 1. A plan executes; joint states and exposure events match it.
TEST_F(StageDriverTest, PlanExecutesAndStatesMatchThePlan) {
  const double x0 = current_position();
  ASSERT_NEAR(x0, 0.0, 1e-9);  // home_position
  const CapturePlan plan = plan_capture(request(0.0, 20.0));
  rec.clear();
  std::mutex fb_mutex;
  std::vector<ExecuteTrajectoryFeedback> feedback;
  a_->sendGoal(goal_for(plan, "rostest-1"), Client::SimpleDoneCallback(), Client::SimpleActiveCallback(),
               [&](const ExecuteTrajectoryFeedbackConstPtr& fb) {
                 std::lock_guard<std::mutex> l(fb_mutex);
                 feedback.push_back(*fb);
               });
  ASSERT_TRUE(a_->waitForResult(ros::Duration(20)));
  ASSERT_EQ(a_->getState(), State::SUCCEEDED) << a_->getState().getText();
  const auto res = a_->getResult();
  EXPECT_TRUE(res->success) << res->message;
  EXPECT_NEAR(res->final_position, 20.0, 1e-9);
  EXPECT_EQ(res->drive_rule_violations, 0u);
  EXPECT_GT(res->timing.edges, 2 * 20 * 160u);
  ros::Duration(0.3).sleep();

  // Feedback: t is the plan time of the last played edge, so the position is the plan's there
  // (within what a 10 ms preemption between the two reads moves), and t inside the exposure
  // window means the carriage is inside x_eps -+ gamma; progress is the edge fraction.
  {
    std::lock_guard<std::mutex> l(fb_mutex);
    ASSERT_GT(feedback.size(), 5u);
    std::size_t exposing = 0;
    for (std::size_t i = 0; i < feedback.size(); ++i) {
      const ExecuteTrajectoryFeedback& fb = feedback[i];
      EXPECT_GE(fb.t, plan.move.t_begin());
      EXPECT_LE(fb.t, plan.move.t_end() + 1e-6);
      if (i > 0) {
        EXPECT_GE(fb.t, feedback[i - 1].t);
      }
      EXPECT_NEAR(fb.position, plan.move.state(fb.t).x, 0.5) << "t = " << fb.t;
      EXPECT_GE(fb.progress, 0.0);
      EXPECT_LE(fb.progress, 1.0);
      if (fb.t >= plan.exposure_start && fb.t <= plan.exposure_end) {
        ++exposing;
        EXPECT_GE(fb.position, 10.0 - 3.0 - 0.5);
        EXPECT_LE(fb.position, 10.0 + 3.0 + 0.5);
      }
    }
    EXPECT_GT(exposing, 0u);
  }

  std::lock_guard<std::mutex> l(rec.m);
  ASSERT_EQ(rec.commanded.size(), 1u);
  const ros::Time t_zero = rec.commanded[0].header.stamp;
  // Joint states during the move follow the plan.
  std::size_t during = 0;
  for (const auto& j : rec.joints) {
    const double t = (j.header.stamp - t_zero).toSec();
    if (t < plan.move.t_begin() || t > plan.move.t_end()) continue;
    ++during;
    EXPECT_NEAR(j.position[0] * 1e3, plan.move.state(t).x, 0.5) << "t = " << t;
  }
  EXPECT_GT(during, static_cast<std::size_t>(0.5 * 100 * (plan.t_final - plan.request.t0)));
  EXPECT_NEAR(rec.joints.back().position[0] * 1e3, 20.0, 1e-9);
  // The exposure event: trigger edges at the plan's exposure window, same mapping.
  ASSERT_EQ(rec.exposures.size(), 1u);
  const ExposureEvent& ev = rec.exposures[0];
  EXPECT_EQ(ev.trajectory_id, "rostest-1");
  EXPECT_NEAR((ev.start - t_zero).toSec(), plan.exposure_start, 5e-3);
  EXPECT_NEAR((ev.end - t_zero).toSec(), plan.exposure_end, 5e-3);
  EXPECT_NEAR((ev.mid - t_zero).toSec(), 0.5 * (plan.exposure_start + plan.exposure_end), 5e-3);
  EXPECT_EQ(ev.header.stamp, ev.start);
  EXPECT_NEAR(ev.x_start, 10.0 - 3.0, 0.1);
  EXPECT_NEAR(ev.x_end, 10.0 + 3.0, 0.1);
  // The executed (ground truth) trajectory ends at xf, stamped with the same t = 0.
  ASSERT_EQ(rec.executed.size(), 1u);
  const StageTrajectory& ex = rec.executed[0];
  EXPECT_EQ(ex.kind, StageTrajectory::KIND_EXECUTED);
  EXPECT_EQ(ex.header.stamp, t_zero);
  EXPECT_NEAR(ex.x.back(), 20.0, 1e-6);
  for (std::size_t i = 0; i < ex.t.size(); i += 25)
    EXPECT_NEAR(ex.x[i], plan.move.state(ex.t[i]).x, 0.5) << "t = " << ex.t[i];
  // Per-edge lateness: the goal's statistics, decimated to ~lateness_max_points on plan time.
  ASSERT_EQ(rec.lateness.size(), 1u);
  const EdgeLateness& late = rec.lateness[0];
  EXPECT_EQ(late.trajectory_id, "rostest-1");
  EXPECT_EQ(late.header.stamp, t_zero);
  EXPECT_EQ(late.timing.edges, res->timing.edges);
  EXPECT_DOUBLE_EQ(late.timing.max_us, res->timing.max_us);
  EXPECT_DOUBLE_EQ(late.abort_lateness_us, 0.0);  // test/stage_driver.test: never abort
  ASSERT_EQ(late.t.size(), late.lateness_us.size());
  EXPECT_LE(late.t.size(), 2000u);
  EXPECT_GE(late.t.size(), 1000u);
  EXPECT_EQ(late.edges_per_point, (late.timing.edges + 1999) / 2000);
  EXPECT_GE(late.t.front(), plan.move.t_begin());
  EXPECT_LE(late.t.back(), plan.move.t_end() + 1e-3);  // the last STEP pulse ends after the move
  EXPECT_NEAR(*std::max_element(late.lateness_us.begin(), late.lateness_us.end()),
              late.timing.max_us, 1e-3 * late.timing.max_us + 1e-3);
}

// 1b. Mid-move (test/stage_driver.test: the mock): ~exposure, ~psf and ~exposed_executed come
// before the action's result, once, equal to the result's exposure, PSF and executed motion
// (its prefix); the ~ground_truth_slice messages (positions only) join up to ~ground_truth's t and x.
TEST_F(StageDriverTest, MidMoveMessagesComeBeforeTheResultAndEqualTheFinalOnes) {
  const double x0 = current_position();
  const CapturePlan plan = plan_capture(request(x0, 20.0));
  rec.clear();
  ros::WallTime result_at;
  a_->sendGoal(goal_for(plan, "rostest-early"),
               [&](const State&, const ExecuteTrajectoryResultConstPtr&) { result_at = ros::WallTime::now(); });
  ASSERT_TRUE(a_->waitForResult(ros::Duration(20)));
  ASSERT_EQ(a_->getState(), State::SUCCEEDED) << a_->getState().getText();
  const auto res = a_->getResult();
  ros::Duration(0.5).sleep();
  std::lock_guard<std::mutex> l(rec.m);
  // roscpp numbers header.seq per publisher: compare the rest.
  const auto unnumbered = [](auto m) {
    m.header.seq = 0;
    return m;
  };
  ASSERT_EQ(rec.exposures.size(), 1u);
  EXPECT_TRUE(unnumbered(rec.exposures[0]) == unnumbered(res->exposure));
  EXPECT_LT(rec.exposure_arrivals[0], result_at);
  ASSERT_EQ(rec.psfs.size(), 1u);
  EXPECT_TRUE(unnumbered(rec.psfs[0].second) == unnumbered(res->psf));
  EXPECT_EQ(rec.psfs[0].second.trajectory_id, "rostest-early");
  EXPECT_LT(rec.psfs[0].first, result_at);
  ASSERT_EQ(rec.exposed_executed.size(), 1u);
  const StageTrajectory& ee = rec.exposed_executed[0].second;
  EXPECT_LT(rec.exposed_executed[0].first, result_at);
  const StageTrajectory& ex = res->executed;
  EXPECT_EQ(ee.header.stamp, ex.header.stamp);
  EXPECT_EQ(ee.header.frame_id, ex.header.frame_id);
  EXPECT_EQ(ee.kind, StageTrajectory::KIND_EXECUTED);
  EXPECT_EQ(ee.exposure_start, ex.exposure_start);
  EXPECT_EQ(ee.exposure_end, ex.exposure_end);
  EXPECT_EQ(ee.exposure_start_x, ex.exposure_start_x);
  EXPECT_EQ(ee.exposure_end_x, ex.exposure_end_x);
  EXPECT_TRUE(ee.spec == ex.spec);
  ASSERT_LT(ee.t.size(), ex.t.size());
  EXPECT_GE(ee.t.back(), plan.exposure_end + 0.06);  // config/mock_stage.yaml early_motion_margin
  for (std::size_t k = 0; k < ee.t.size(); ++k)
    ASSERT_TRUE(ee.t[k] == ex.t[k] && ee.x[k] == ex.x[k] && ee.v[k] == ex.v[k] && ee.a[k] == ex.a[k]) << k;
  // Slices: continuous, the first ones before the result, together ~ground_truth.
  ASSERT_EQ(rec.ground_truth.size(), 1u);
  const StageTrajectory& gt = rec.ground_truth[0].second;
  ASSERT_GT(rec.slices.size(), 10u);
  EXPECT_LT(rec.slices.front().first, result_at);
  std::vector<double> t, x;
  for (std::size_t i = 0; i < rec.slices.size(); ++i) {
    const StageTrajectory& s = rec.slices[i].second;
    EXPECT_EQ(s.header.stamp, gt.header.stamp);
    ASSERT_FALSE(s.t.empty());
    ASSERT_TRUE(s.v.empty() && s.a.empty()) << "slice " << i << ": positions only";
    const std::size_t skip = i == 0 ? 0 : 1;
    if (i > 0) {
      ASSERT_TRUE(s.t[0] == t.back() && s.x[0] == x.back()) << "slice " << i << " does not continue the one before";
    }
    t.insert(t.end(), s.t.begin() + skip, s.t.end());
    x.insert(x.end(), s.x.begin() + skip, s.x.end());
  }
  EXPECT_TRUE(t == gt.t && x == gt.x) << t.size() << " joined samples, " << gt.t.size() << " in ~ground_truth";
  std::cout << "mid-move: exposure " << (result_at - rec.exposure_arrivals[0]).toSec() * 1e3
            << " ms before the result, exposed_executed " << (result_at - rec.exposed_executed[0].first).toSec() * 1e3
            << " ms before; " << rec.slices.size() << " slices; lateness p99 " << res->timing.p99_us
            << " us, max " << res->timing.max_us << " us over " << res->timing.edges << " edges" << std::endl;
}

// 2. A second goal while one runs is rejected; the first completes.
TEST_F(StageDriverTest, SecondGoalWhileBusyIsRejected) {
  const double x0 = current_position();
  const CapturePlan plan = plan_capture(request(x0, 20.0));
  a_->sendGoal(goal_for(plan, "rostest-2a"));
  ros::Duration(0.2).sleep();
  ASSERT_EQ(a_->getState(), State::ACTIVE);
  b_->sendGoal(goal_for(plan, "rostest-2b"));
  ASSERT_TRUE(b_->waitForResult(ros::Duration(5)));
  EXPECT_EQ(b_->getState(), State::REJECTED);
  EXPECT_NE(b_->getResult()->message.find("busy"), std::string::npos) << b_->getResult()->message;
  ASSERT_TRUE(a_->waitForResult(ros::Duration(20)));
  EXPECT_EQ(a_->getState(), State::SUCCEEDED);
  EXPECT_NEAR(a_->getResult()->final_position, x0 + 20.0, 1e-9);
}

// 3. Cancel mid-move: a stop ramp within the limits, then rest.
TEST_F(StageDriverTest, CancelMidMoveEndsAtRest) {
  const double x0 = current_position();
  const CapturePlan plan = plan_capture(request(x0, 20.0));
  rec.clear();
  a_->sendGoal(goal_for(plan, "rostest-3"));
  ros::Duration(0.35).sleep();
  double x_cancel;
  {
    std::lock_guard<std::mutex> l(rec.m);
    ASSERT_FALSE(rec.joints.empty());
    x_cancel = rec.joints.back().position[0] * 1e3;
  }
  a_->cancelGoal();
  ASSERT_TRUE(a_->waitForResult(ros::Duration(10)));
  EXPECT_EQ(a_->getState(), State::PREEMPTED) << a_->getState().toString();
  const auto res = a_->getResult();
  EXPECT_FALSE(res->success);
  const double xf = res->final_position;
  EXPECT_GT(xf, x0);
  EXPECT_LT(xf, x0 + 20.0 - 0.1);
  // Stopping distance within a_max: at most v^2 / (2 a_max) past where it was (v <= v_e = 40,
  // plus what it moved in the 20 ms the joint state and cancel took).
  EXPECT_LE(xf - x_cancel, 40.0 * 40.0 / (2 * 20000.0) + 40.0 * 0.05 + 0.5);
  // At rest: the position stays put and the velocity is 0.
  ros::Duration(0.3).sleep();
  {
    std::lock_guard<std::mutex> l(rec.m);
    EXPECT_NEAR(rec.joints.back().position[0] * 1e3, xf, 1e-9);
    EXPECT_EQ(rec.joints.back().velocity[0], 0.0);
  }
  ros::Duration(0.2).sleep();
  EXPECT_NEAR(current_position(), xf, 1e-9);
  bool found = false;
  for (const auto& f : res->faults) found |= f.find("cancel") != std::string::npos;
  EXPECT_TRUE(found);
}

// 4. Bad trajectories are rejected and nothing moves.
TEST_F(StageDriverTest, BadTrajectoriesAreRejectedAndNothingMoves) {
  const double x0 = current_position();
  ASSERT_LT(x0, 80.0);
  const ExecuteTrajectoryGoal good = goal_for(plan_capture(request(x0, 20.0)), "rostest-4");
  {
    ExecuteTrajectoryGoal g = good;
    std::swap(g.trajectory.t[5], g.trajectory.t[6]);
    expect_rejected_and_still(*a_, g, "increase");
  }
  {
    ExecuteTrajectoryGoal g = good;
    g.trajectory.x[10] = NAN;
    expect_rejected_and_still(*a_, g, "finite");
  }
  {
    // Beyond the driver's travel (0 .. 120), though within the message's own limits.
    const ExecuteTrajectoryGoal g = goal_for(plan_capture(request(x0, 130.0 - x0)), "rostest-4c");
    expect_rejected_and_still(*a_, g, "travel");
  }
  {
    // 150 mm/s: within the stage's v_max (250) but above the drive's 20 kHz / 160 = 125 mm/s.
    const ExecuteTrajectoryGoal g = goal_for(plan_capture(request(x0, 30.0, 150.0, 10.0)), "rostest-4d");
    expect_rejected_and_still(*a_, g, "at most 125 mm/s");
  }
  {
    // Samples that are not the plan their spec gives.
    ExecuteTrajectoryGoal g = good;
    g.trajectory.x[40] += 0.01;
    expect_rejected_and_still(*a_, g, "disagrees");
  }
  {
    // Not starting where the carriage is.
    const ExecuteTrajectoryGoal g = goal_for(plan_capture(request(x0 + 1.0, 20.0)), "rostest-4f");
    expect_rejected_and_still(*a_, g, "carriage");
  }
  // And the good one still runs.
  a_->sendGoal(good);
  ASSERT_TRUE(a_->waitForResult(ros::Duration(20)));
  EXPECT_EQ(a_->getState(), State::SUCCEEDED) << a_->getState().getText();
}
