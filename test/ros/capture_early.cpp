// rostest: the capture coordinator restores the exposure while the move still runs
// (test/capture_early.test). This node plays the stage driver and the camera: a fake
// stage_driver/execute action (with move_to and stop) that, at the exposure end, sends the
// exposure event and the executed PSF (stage_driver/exposure, stage_driver/psf, as the driver
// does mid-move) and the exposure's image (camera/image_raw), then HOLDS its result until
// coordinator/restored of that exposure came (at most kHold s) or the goal was cancelled.
//   1. with both early messages, ~restored goes out while the move is held: before the move's
//      result, and the capture succeeds once the result comes;
//   2. without them (a driver that sends everything at the end) the capture restores from
//      the move's result, as before;
//   3. the exposure event early but the executed PSF only in the result (today's mock stage
//      driver): the image is taken mid-move, the deblur waits for the result's PSF;
//   4. a move aborted for lateness after ~restored went out still retries the capture (its
//      report says so), and the retry succeeds;
//   5. a cancel during the early deblur (2000 RL iterations) cancels the held move (the fake
//      sees the preempt and the stop service), ends the capture naming the deblurring, and
//      its result comes in under half the uncancelled run's deblur time (RL stopped).
// Order is checked, never speed.
#include "erfinv_stage/ros/capture_action.hpp"
#include "erfinv_stage/ros/messages.hpp"

#include <actionlib/client/simple_action_client.h>
#include <actionlib/server/simple_action_server.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/image_encodings.h>
#include <std_srvs/Trigger.h>

#include <atomic>
#include <cmath>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "capture_goal.hpp"

using namespace erfinv_stage;
using Client = actionlib::SimpleActionClient<CaptureAction>;
using State = actionlib::SimpleClientGoalState;

namespace {

constexpr double kHold = 8.0;  // s: the longest the fake holds a result (< move_timeout_margin)

// How the fake stage driver plays the next moves.
struct Scenario {
  bool early_exposure = true;  // stage_driver/exposure at the exposure end, mid-move
  bool early_psf = true;       // stage_driver/psf then too (else only in the result)
  bool hold_until_restored = true;  // else hold the result kHold / 8 s whatever came
  int aborted_late = 0;        // the first n moves end aborted for lateness
};

class FakeStage {
 public:
  explicit FakeStage(ros::NodeHandle& nh)
      : server_(nh, "stage_driver/execute", [this](const ExecuteTrajectoryGoalConstPtr& g) { execute(*g); },
                false) {
    exposure_pub_ = nh.advertise<ExposureEvent>("stage_driver/exposure", 4);
    psf_pub_ = nh.advertise<PSF>("stage_driver/psf", 4);
    image_pub_ = nh.advertise<sensor_msgs::Image>("camera/image_raw", 2);
    restored_sub_ = nh.subscribe<sensor_msgs::Image>("coordinator/restored", 4,
                                                     [this](const sensor_msgs::Image::ConstPtr& m) {
                                                       std::lock_guard<std::mutex> l(mutex_);
                                                       restored_.push_back(m->header.stamp);
                                                     });
    move_to_ = nh.advertiseService("stage_driver/move_to", &FakeStage::move_to, this);
    stop_ = nh.advertiseService("stage_driver/stop", &FakeStage::stop, this);
    server_.start();
  }

  void play(const Scenario& s) {
    std::lock_guard<std::mutex> l(mutex_);
    scenario_ = s;
    moves = 0;
    stops = 0;
    preempted = false;
    before_restored_.clear();
  }
  bool restored_at(const ros::Time& stamp) {
    std::lock_guard<std::mutex> l(mutex_);
    for (const ros::Time& t : restored_)
      if (t == stamp) return true;
    return false;
  }

  std::atomic<int> moves{0}, stops{0};
  std::atomic<bool> preempted{false};
  // Per move: its result went out before ~restored of its exposure.
  std::vector<bool> results_before_restored() {
    std::lock_guard<std::mutex> l(mutex_);
    return before_restored_;
  }

 private:
  bool move_to(MoveTo::Request& req, MoveTo::Response& res) {
    res.success = true;
    res.final_position = req.position;
    return true;
  }
  bool stop(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    ++stops;
    res.success = true;
    return true;
  }
  void execute(const ExecuteTrajectoryGoal& goal) {
    const StageTrajectory& traj = goal.trajectory;
    Scenario s;
    {
      std::lock_guard<std::mutex> l(mutex_);
      s = scenario_;
    }
    const int move = ++moves;
    const ros::Time t0 = ros::Time::now();  // plan t = 0
    ExposureEvent e;
    e.header.stamp = e.start = t0 + ros::Duration(traj.exposure_start);
    e.end = t0 + ros::Duration(traj.exposure_end);
    e.mid = e.start + ros::Duration(0.5 * (traj.exposure_end - traj.exposure_start));
    e.trajectory_id = traj.trajectory_id;
    e.x_start = traj.exposure_start_x;
    e.x_end = traj.exposure_end_x;
    PSF psf;
    psf.header.stamp = e.start;
    psf.trajectory_id = traj.trajectory_id;
    psf.source = PSF::SOURCE_EXECUTED;
    psf.px_per_mm = 8.0;
    psf.angle_deg = 180.0;
    psf.width = 9;
    psf.height = 1;
    psf.kernel.assign(9, 1.0f / 9.0f);
    sensor_msgs::Image image;  // the exposure: a ramp with a bright bar (something to deblur)
    image.header.stamp = e.start;
    image.header.frame_id = "camera";
    image.width = 640;
    image.height = 480;
    image.encoding = sensor_msgs::image_encodings::MONO8;
    image.step = image.width;
    image.data.resize(image.step * image.height);
    for (std::size_t i = 0; i < image.data.size(); ++i)
      image.data[i] = static_cast<uint8_t>(40 + (i % image.width) / 4 + ((i % image.width) / 20 % 4 == 0 ? 80 : 0));

    ros::Time::sleepUntil(e.end);
    if (s.early_exposure) exposure_pub_.publish(e);
    if (s.early_psf) psf_pub_.publish(psf);
    image_pub_.publish(image);

    const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(s.hold_until_restored ? kHold : kHold / 8);
    while (ros::WallTime::now() < until && !server_.isPreemptRequested() && ros::ok()) {
      if (s.hold_until_restored && restored_at(e.start)) break;
      ros::WallDuration(0.005).sleep();
    }
    ExecuteTrajectoryResult r;
    r.executed = traj;
    r.exposure = e;
    r.psf = psf;
    r.final_position = traj.x.empty() ? 0.0 : traj.x.back();
    r.timing.edges = 1000;
    r.psf_l1_executed_vs_planned = 0.01;
    {
      std::lock_guard<std::mutex> l(mutex_);
      before_restored_.push_back(!restored_at_locked(e.start));
    }
    if (server_.isPreemptRequested()) {
      preempted = true;
      r.message = "cancelled";
      server_.setPreempted(r);
      return;
    }
    if (move <= s.aborted_late) {
      r.success = false;
      r.timing.aborted_late = true;
      r.message = "an edge 900 us late";
      server_.setAborted(r, r.message);
      return;
    }
    r.success = true;
    r.message = "done";
    server_.setSucceeded(r);
  }
  bool restored_at_locked(const ros::Time& stamp) const {
    for (const ros::Time& t : restored_)
      if (t == stamp) return true;
    return false;
  }

  std::mutex mutex_;
  Scenario scenario_;
  std::vector<ros::Time> restored_;
  std::vector<bool> before_restored_;
  actionlib::SimpleActionServer<ExecuteTrajectoryAction> server_;
  ros::Publisher exposure_pub_, psf_pub_, image_pub_;
  ros::Subscriber restored_sub_;
  ros::ServiceServer move_to_, stop_;
};

class CaptureEarly : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    nh_ = new ros::NodeHandle;
    stage_ = new FakeStage(*nh_);
    client_ = new Client("coordinator/capture", true);
    ASSERT_TRUE(client_->waitForServer(ros::Duration(60))) << "coordinator/capture is not up";
    ros::WallDuration(1.0).sleep();  // the coordinator's subscriptions connect
  }
  static void TearDownTestSuite() {
    delete client_;
    delete stage_;
    delete nh_;
  }
  static CaptureReport capture(const CaptureGoal& goal) {
    client_->sendGoal(goal);
    EXPECT_TRUE(client_->waitForResult(ros::Duration(60)));
    const auto result = client_->getResult();
    return result ? result->report : CaptureReport();
  }
  static ros::NodeHandle* nh_;
  static FakeStage* stage_;
  static Client* client_;
};
ros::NodeHandle* CaptureEarly::nh_ = nullptr;
FakeStage* CaptureEarly::stage_ = nullptr;
Client* CaptureEarly::client_ = nullptr;

TEST_F(CaptureEarly, TheRestoredImageGoesOutBeforeTheMovesResult) {
  stage_->play({});
  const CaptureReport r = capture(capture_goal("erfinv", false));
  ASSERT_TRUE(r.success) << r.message;
  ASSERT_EQ(stage_->results_before_restored().size(), 1u);
  EXPECT_FALSE(stage_->results_before_restored()[0])
      << "the coordinator waited for the move's result before restoring (held " << kHold << " s)";
  const CapturePhaseTimes& ms = r.phase_ms;
  EXPECT_GT(ms.move_after_exposure, ms.exposure_end_to_restored) << "the move ended after ~restored";
  EXPECT_LE(ms.exposure_end_to_restored, ms.exposure_end_to_compare);
  EXPECT_EQ(r.psf_used, "executed");
  EXPECT_EQ(r.attempts, 1u);
  ROS_INFO("early: exposure end -> restored %.1f ms, -> the move's result %.1f ms (image %.1f, "
           "estimate %.1f, deblur %.1f ms)", ms.exposure_end_to_restored, ms.move_after_exposure,
           ms.image, ms.estimate, ms.deblur);
}

TEST_F(CaptureEarly, WithoutEarlyMessagesItRestoresFromTheMovesResult) {
  Scenario s;
  s.early_exposure = s.early_psf = false;
  s.hold_until_restored = false;
  stage_->play(s);
  const CaptureReport r = capture(capture_goal("erfinv", false));
  ASSERT_TRUE(r.success) << r.message;
  ASSERT_EQ(stage_->results_before_restored().size(), 1u);
  EXPECT_TRUE(stage_->results_before_restored()[0]);
  EXPECT_LT(r.phase_ms.move_after_exposure, r.phase_ms.exposure_end_to_restored);
  EXPECT_EQ(r.psf_used, "executed") << "the result's executed PSF";
}

TEST_F(CaptureEarly, AnEarlyExposureWithThePsfOnlyInTheResultDeblursWithTheResultsPsf) {
  Scenario s;
  s.early_psf = false;
  s.hold_until_restored = false;
  stage_->play(s);
  const CaptureReport r = capture(capture_goal("erfinv", false));
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_TRUE(stage_->results_before_restored().at(0)) << "no executed PSF before the result";
  const CapturePhaseTimes& ms = r.phase_ms;
  EXPECT_LT(ms.image, ms.move_after_exposure) << "the image was taken while the move was held";
  EXPECT_GT(ms.exposure_end_to_restored, ms.move_after_exposure) << "the executed PSF came with the result";
  EXPECT_EQ(r.psf_used, "executed");
}

TEST_F(CaptureEarly, AMoveAbortedLateAfterTheRestoredImageStillRetriesTheCapture) {
  Scenario s;
  s.aborted_late = 1;
  stage_->play(s);
  const CaptureReport r = capture(capture_goal("erfinv", false));
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_EQ(r.attempts, 2u);
  EXPECT_EQ(stage_->moves, 2);
  ASSERT_EQ(r.retries.size(), 1u);
  EXPECT_NE(r.retries[0].find("after ~restored went out"), std::string::npos) << r.retries[0];
  EXPECT_NE(r.message.find("RETRIED"), std::string::npos) << r.message;
  // with no retry left, it fails the capture
  s.aborted_late = 2;
  stage_->play(s);
  const CaptureReport failed = capture(capture_goal("erfinv", false));
  EXPECT_FALSE(failed.success);
  EXPECT_NE(failed.message.find("after ~restored went out"), std::string::npos) << failed.message;
  EXPECT_TRUE(std::isfinite(failed.phase_ms.exposure_end_to_restored)) << "~restored went out";
}

TEST_F(CaptureEarly, ACancelDuringTheEarlyDeblurStopsTheMoveAndRichardsonLucy) {
  CaptureGoal g = capture_goal("erfinv", false);
  g.iterations = 2000;
  stage_->play({});
  const CaptureReport full = capture(g);  // how long RL takes uncancelled
  ASSERT_TRUE(full.success) << full.message;
  stage_->play({});
  std::mutex m;
  std::string phase;
  client_->sendGoal(g, Client::SimpleDoneCallback(), Client::SimpleActiveCallback(),
                    [&](const CaptureFeedbackConstPtr& fb) {
                      std::lock_guard<std::mutex> l(m);
                      phase = fb->phase;
                    });
  const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(30);
  for (;;) {
    {
      std::lock_guard<std::mutex> l(m);
      if (phase == "deblurring") break;
    }
    ASSERT_LT(ros::WallTime::now(), until) << "never deblurred (phase " << phase << ")";
    ASSERT_FALSE(client_->getState().isDone()) << client_->getResult()->report.message;
    ros::WallDuration(0.005).sleep();
  }
  ros::WallDuration(0.02).sleep();
  ASSERT_FALSE(stage_->preempted) << "the move must still be running";
  const ros::WallTime t_cancel = ros::WallTime::now();
  client_->cancelGoal();
  ASSERT_TRUE(client_->waitForResult(ros::Duration(60)));
  const double after_cancel_ms = (ros::WallTime::now() - t_cancel).toSec() * 1e3;
  EXPECT_EQ(client_->getState(), State::PREEMPTED);
  const CaptureReport& r = client_->getResult()->report;
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.message.find("deblurring"), std::string::npos) << r.message;
  EXPECT_TRUE(stage_->preempted) << "the move was not cancelled";
  EXPECT_GE(stage_->stops, 1) << "stage_driver/stop was not called";
  EXPECT_FALSE(std::isfinite(r.phase_ms.exposure_end_to_restored)) << "~restored went out";
  // RL stopped between iterations: a relative bound, as in robustness.cpp
  ROS_INFO("2000 RL iterations: %.0f ms uncancelled; the cancelled capture's result %.0f ms after the cancel",
           full.phase_ms.deblur, after_cancel_ms);
  EXPECT_LT(after_cancel_ms, 0.5 * full.phase_ms.deblur) << "RL ran on after the cancel";
}

}  // namespace
