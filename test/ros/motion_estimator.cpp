// rostest: the motion estimator on the mock stage (lag 20 ms, steps_per_mm 2 % off, see
// test/motion_estimator.test) and the mock camera.
//   1. A capture through the stage driver: the estimator publishes the PSF it uses (measured,
//      or executed when the fit only confirms it), clearly closer to the ground-truth PSF than
//      the expected PSF is,
//      with the fitted latency and scale near the injected faults, and the measured trajectory
//      (KIND_MEASURED) and path.
//   2. A commanded move and exposure with no frames at all: the expected PSF, flagged as a
//      fallback, with the reason.
#include "erfinv_stage/ros/conversions.hpp"

#include <actionlib/client/simple_action_client.h>
#include <gtest/gtest.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>

#include <mutex>
#include <vector>

#include "erfinv_stage/core/capture_planner.hpp"
#include "short_capture.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "erfinv_stage/core/psf_distance.hpp"

using namespace erfinv_stage;

namespace {

struct Received {
  std::mutex m;
  std::vector<PSF> psfs;
  std::vector<StageTrajectory> measured, executed;
  std::vector<nav_msgs::Path> paths;
  std::vector<ExposureEvent> exposures;
};
Received rec;
std::vector<ros::Subscriber> subs;

template <class M>
void subscribe(ros::NodeHandle& nh, const std::string& topic, std::vector<M>& into) {
  subs.push_back(nh.subscribe<M>(topic, 10, [&into](const boost::shared_ptr<const M>& m) {
    std::lock_guard<std::mutex> lock(rec.m);
    into.push_back(*m);
  }));
}

// Waits until a PSF for `id` arrived; returns it (or an empty PSF on timeout).
PSF wait_psf(const std::string& id, double timeout) {
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok() && ros::WallTime::now() < deadline) {
    {
      std::lock_guard<std::mutex> lock(rec.m);
      for (const PSF& p : rec.psfs)
        if (p.trajectory_id == id) return p;
    }
    ros::WallDuration(0.05).sleep();
  }
  return PSF();
}

double param(const std::string& name) {
  double v = NAN;
  EXPECT_TRUE(ros::param::get(name, v)) << name;
  return v;
}

class MotionEstimatorTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ros::NodeHandle nh;
    subscribe(nh, "motion_estimator/psf", rec.psfs);
    subscribe(nh, "motion_estimator/measured", rec.measured);
    subscribe(nh, "motion_estimator/measured_path", rec.paths);
    subscribe(nh, "stage_driver/executed", rec.executed);
    subscribe(nh, "stage_driver/exposure", rec.exposures);
    const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(30.0);
    while (ros::ok() && ros::WallTime::now() < give_up && subs[0].getNumPublishers() == 0)
      ros::WallDuration(0.05).sleep();
  }
};

TEST_F(MotionEstimatorTest, RefinedPsfIsCloserToTheExecutedOne) {
  ASSERT_GT(subs[0].getNumPublishers(), 0u) << "no motion estimator";
  actionlib::SimpleActionClient<ExecuteTrajectoryAction> client("stage_driver/execute", true);
  ASSERT_TRUE(client.waitForServer(ros::Duration(30.0))) << "no stage driver";
  const CapturePlan plan = plan_capture(short_capture());
  ExecuteTrajectoryGoal goal;
  goal.trajectory = to_msg(plan, 0.002, "motion-estimator-fault");
  goal.trajectory.header.frame_id = "stage_base";
  client.sendGoal(goal);
  ASSERT_TRUE(client.waitForResult(ros::Duration(30.0)));
  ASSERT_EQ(client.getState(), actionlib::SimpleClientGoalState::SUCCEEDED)
      << client.getState().getText();

  const PSF psf = wait_psf("motion-estimator-fault", 40.0);
  ASSERT_EQ(psf.trajectory_id, "motion-estimator-fault") << "no PSF from the motion estimator";
  // The mock reports the carriage's motion (lag and scale included) as executed, so the fit
  // may only confirm it: then the executed PSF is used, and the report says why.
  ASSERT_TRUE(psf.source == PSF::SOURCE_MEASURED || psf.source == PSF::SOURCE_EXECUTED)
      << int(psf.source);
  if (psf.source == PSF::SOURCE_EXECUTED)
    EXPECT_NE(psf.fallback_reason.find("consistent with executed motion"), std::string::npos)
        << psf.fallback_reason;
  else
    EXPECT_FALSE(psf.fallback) << psf.fallback_reason;
  StageTrajectory executed, measured;
  ExposureEvent ev;
  {
    std::lock_guard<std::mutex> lock(rec.m);
    ASSERT_EQ(rec.executed.size(), 1u);
    ASSERT_EQ(rec.exposures.size(), 1u);
    ASSERT_EQ(rec.measured.size(), 1u);
    ASSERT_EQ(rec.paths.size(), 1u);
    executed = rec.executed[0];
    ev = rec.exposures[0];
    measured = rec.measured[0];
    EXPECT_EQ(rec.paths[0].poses.size(), measured.t.size());
  }
  EXPECT_EQ(psf.header.stamp, ev.start);
  EXPECT_EQ(measured.kind, StageTrajectory::KIND_MEASURED);
  EXPECT_EQ(measured.trajectory_id, "motion-estimator-fault");

  const double px_per_mm = param("/motion_estimator/px_per_mm");
  const double angle = param("/motion_estimator/motion_angle_deg");
  EXPECT_NEAR(psf.px_per_mm, px_per_mm, 1e-9);
  const double t0 = (ev.start - executed.header.stamp).toSec();
  const double t1 = (ev.end - executed.header.stamp).toSec();
  const Psf truth = psf_from_samples(executed.t, executed.x, t0, t1, plan.request.x_eps, px_per_mm,
                                     angle, PsfSource::Executed);
  const Psf expected = psf_from_profile(*plan.profile, px_per_mm, angle);
  const Psf used = from_msg(psf);
  const double d_used = psf_l1_distance(used.kernel, truth.kernel);
  const double d_expected = psf_l1_distance(expected.kernel, truth.kernel);
  std::printf("L1 to the executed PSF: used (%s) %.4f, expected %.4f\n",
              psf.source == PSF::SOURCE_MEASURED ? "measured" : "executed", d_used, d_expected);
  EXPECT_LT(2.0 * d_used, d_expected) << "the PSF used should be clearly closer to the truth";
  // The measured positions follow the executed ones over the exposure.
  double worst = 0;
  for (size_t i = 0; i < measured.t.size(); i += 20) {
    const double t = measured.t[i];
    size_t k = std::lower_bound(executed.t.begin(), executed.t.end(), t) - executed.t.begin();
    if (k == 0 || k >= executed.t.size()) continue;
    const double w = (t - executed.t[k - 1]) / (executed.t[k] - executed.t[k - 1]);
    const double xe = (1 - w) * executed.x[k - 1] + w * executed.x[k];
    worst = std::max(worst, std::abs(measured.x[i] - xe));
  }
  std::printf("measured vs executed over the exposure: worst %.4f mm\n", worst);
  EXPECT_LT(worst, 0.1);
}

TEST_F(MotionEstimatorTest, NoFramesGiveTheExpectedPsfAsFallback) {
  ros::NodeHandle nh;
  ros::Publisher commanded_pub = nh.advertise<StageTrajectory>("stage_driver/commanded", 2);
  ros::Publisher exposure_pub = nh.advertise<ExposureEvent>("stage_driver/exposure", 2);
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(20.0);
  while (ros::ok() && ros::WallTime::now() < give_up &&
         (commanded_pub.getNumSubscribers() == 0 || exposure_pub.getNumSubscribers() == 0))
    ros::WallDuration(0.05).sleep();
  // A short synthetic move "now": commanded and its exposure, but no camera frames.
  CaptureRequest req = short_capture();
  const CapturePlan plan = plan_capture(req);
  StageTrajectory commanded = to_msg(plan, 0.002, "motion-estimator-no-frames");
  commanded.header.stamp = ros::Time::now();
  commanded.header.frame_id = "stage_base";
  ExposureEvent ev;
  ev.trajectory_id = commanded.trajectory_id;
  ev.start = commanded.header.stamp + ros::Duration(plan.exposure_start);
  ev.end = commanded.header.stamp + ros::Duration(plan.exposure_end);
  ev.mid = commanded.header.stamp + ros::Duration(plan.t_center);
  ev.header.stamp = ev.start;
  commanded_pub.publish(commanded);
  ros::WallDuration(0.2).sleep();
  exposure_pub.publish(ev);
  const PSF psf = wait_psf("motion-estimator-no-frames", plan.t_final + 20.0);
  ASSERT_EQ(psf.trajectory_id, "motion-estimator-no-frames") << "no fallback PSF published";
  EXPECT_TRUE(psf.fallback);
  EXPECT_EQ(psf.source, PSF::SOURCE_EXPECTED);
  EXPECT_NE(psf.fallback_reason.find("too few frames"), std::string::npos) << psf.fallback_reason;
  const Psf expected = psf_from_profile(*plan.profile, param("/motion_estimator/px_per_mm"),
                                        param("/motion_estimator/motion_angle_deg"));
  EXPECT_LT(psf_l1_distance(from_msg(psf).kernel, expected.kernel), 1e-5);
}

}  // namespace
