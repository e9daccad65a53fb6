// rostest: whole captures on the mock stage and the mock camera (test/capture_e2e.test): the
// coordinator plans, positions, executes, images, refines the PSF and restores.
//   1. every profile captures and restores: MSE(restored) < MSE(blurred), with the expected PSF
//      and (but linear, see below) with the refined one; the report's phase times are all there
//      and the ones after the exposure end fit within its exposure end -> restored latency;
//   2. (faults and the PSF choice: test/ros/psf_choice.cpp);
//   3. cancel mid-capture: a failed (preempted) result that says so, the stage at rest within
//      its travel (joint_states velocity 0);
//   4. a goal while a capture runs is rejected with the reason;
//   5. 20 captures in a row with no failure, and the manager's resident memory (VmRSS) grows by
//      at most kAllowedRssGrowthMb (16 MB) between the 3rd and the 20th capture: measured 1.3 -
//      3.9 MB; keeping one capture's stream (~120 x 150 kB) would add ~300 MB, and four 320 x 240
//      float images per capture ~20 MB.
//   6. ~restored (the PSF used) goes out before the comparison runs: the coordinator's own stamps
//      (phase_ms.exposure_end_to_compare >= exposure_end_to_restored), not the receipt order of
//      two topics here, which ROS does not keep; both images come (order, not speed).
// Images are small (320 x 240 sensor, scene at 1/4) and moves short (x0 50 .. xf 70 mm).
#include "erfinv_stage/ros/conversions.hpp"
#include "erfinv_stage/ros/capture_action.hpp"

#include <actionlib/client/simple_action_client.h>
#include <gtest/gtest.h>
#include <image_transport/image_transport.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>

#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "capture_goal.hpp"
#include "node_pid.hpp"

using namespace erfinv_stage;
using Client = actionlib::SimpleActionClient<CaptureAction>;
using State = actionlib::SimpleClientGoalState;

namespace {

constexpr double kAllowedRssGrowthMb = 16.0;
constexpr double kCaptureTimeout = 60.0;  // s, generous: the VM is shared

std::mutex joints_mutex;
std::vector<sensor_msgs::JointState> joints;

void on_joint_state(const sensor_msgs::JointState::ConstPtr& m) {
  std::lock_guard<std::mutex> l(joints_mutex);
  joints.push_back(*m);
  if (joints.size() > 1000) joints.erase(joints.begin(), joints.begin() + 500);
}

// VmRSS of a node's process, kB.
double rss_kb(const std::string& node) {
  const int pid = test::node_pid(node);
  if (pid < 0) return NAN;
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6));
  return NAN;
}

class CaptureE2E : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    nh_ = new ros::NodeHandle;
    joint_sub_ = new ros::Subscriber(nh_->subscribe("joint_states", 100, &on_joint_state));
    client_ = new Client("coordinator/capture", true);
    ASSERT_TRUE(client_->waitForServer(ros::Duration(60))) << "coordinator/capture is not up";
  }
  static void TearDownTestSuite() {
    delete client_;
    delete joint_sub_;
    delete nh_;
  }

  static CaptureReport capture(Client& client, const CaptureGoal& goal) {
    client.sendGoal(goal);
    EXPECT_TRUE(client.waitForResult(ros::Duration(kCaptureTimeout)))
        << goal.spec.profile << " did not finish within " << kCaptureTimeout << " s";
    const auto result = client.getResult();
    return result ? result->report : CaptureReport();
  }

  static ros::NodeHandle* nh_;
  static ros::Subscriber* joint_sub_;
  static Client* client_;
};
ros::NodeHandle* CaptureE2E::nh_ = nullptr;
ros::Subscriber* CaptureE2E::joint_sub_ = nullptr;
Client* CaptureE2E::client_ = nullptr;

TEST_F(CaptureE2E, EveryProfileCapturesAndRestores) {
  for (const std::string profile : {"linear", "parabolic", "erfinv", "dwell"}) {
    SCOPED_TRACE(profile);
    const CaptureReport r = capture(*client_, capture_goal(profile));
    ASSERT_TRUE(r.success) << r.message;
    EXPECT_EQ(r.profile, profile);
    EXPECT_GT(r.t_final, 0.0);
    EXPECT_GT(r.timing.edges, 0u);
    EXPECT_GT(r.exposure.end, r.exposure.start);
    ASSERT_TRUE(std::isfinite(r.mse_blurred)) << "no latent view";
    EXPECT_LT(r.mse_restored_expected, r.mse_blurred);
    // The PSF used (executed, or measured where the frames support it) too.
    ASSERT_TRUE(std::isfinite(r.mse_restored_refined)) << "no restoration with the PSF used";
    EXPECT_LT(r.mse_restored_refined, r.mse_blurred);
    EXPECT_TRUE(r.psf_used == "executed" || r.psf_used == "measured") << r.psf_used;
    // Phase times (ROS time): every phase ran, and the phases after the exposure end
    // (image arrival, PSF wait, deblur, publish) follow one another within the latency.
    const CapturePhaseTimes& ms = r.phase_ms;
    for (const auto& [name, v] : named_phase_times(ms)) {
      EXPECT_TRUE(std::isfinite(v) && v >= 0) << name << " " << v;
    }
    EXPECT_GT(ms.plan, 0.0);
    EXPECT_GT(ms.move, 1e3 * r.exposure.end.toSec() - 1e3 * r.exposure.start.toSec())
        << "the move holds the exposure";
    EXPECT_GT(ms.deblur, 0.0);
    EXPECT_GE(ms.exposure_end_to_restored + 1.0, ms.image + ms.estimate + ms.deblur + ms.publish)
        << "image " << ms.image << ", estimate " << ms.estimate << ", deblur " << ms.deblur
        << ", publish " << ms.publish;
    EXPECT_LT(ms.exposure_end_to_restored, 1e3 * kCaptureTimeout);
    EXPECT_GE(ms.exposure_end_to_compare, ms.exposure_end_to_restored) << "~restored goes out first";
    std::ostringstream sources;
    for (const auto& s : r.psf_sources) sources << s << "; ";
    ROS_INFO("%s: t_f %.3f s, MSE blurred %.3g, expected %.3g, refined %.3g (%s)", profile.c_str(),
             r.t_final, r.mse_blurred, r.mse_restored_expected, r.mse_restored_refined,
             sources.str().c_str());
  }
}

TEST_F(CaptureE2E, TheRestoredImageGoesOutBeforeTheComparison) {
  // The order is the coordinator's own: it stamps ~restored's publication and the compare
  // phase's start on one clock, in one thread (the report's phase_ms). The order in which this
  // process receives two topics is not ROS's to keep (separate connections and callback
  // queues), so of the images it checks only that both came for this capture (by the stamp,
  // the exposure start; both are latched).
  std::mutex m;
  std::map<std::string, std::vector<ros::Time>> got;
  image_transport::ImageTransport it(*nh_);
  auto sub = [&](const std::string& topic) {
    return it.subscribe(topic, 4, [&, topic](const sensor_msgs::ImageConstPtr& msg) {
      std::lock_guard<std::mutex> l(m);
      got[topic].push_back(msg->header.stamp);
    });
  };
  image_transport::Subscriber restored = sub("coordinator/restored");
  image_transport::Subscriber expected = sub("coordinator/restored_expected");
  const CaptureReport r = capture(*client_, capture_goal("erfinv"));
  ASSERT_TRUE(r.success) << r.message;
  ASSERT_NE(r.psf_used, "expected") << "nothing to compare";
  const CapturePhaseTimes& ms = r.phase_ms;
  EXPECT_GE(ms.exposure_end_to_compare, ms.exposure_end_to_restored)
      << "~restored must not wait for the comparison";
  EXPECT_GT(ms.compare, 0.0);
  EXPECT_TRUE(std::isfinite(r.mse_restored_expected)) << "the comparison ran";
  EXPECT_TRUE(std::isfinite(r.mse_restored_refined));
  const auto came = [&](const std::string& topic) {
    std::lock_guard<std::mutex> l(m);
    for (const ros::Time& stamp : got[topic])
      if (stamp == r.exposure.start) return true;
    return false;
  };
  const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(kCaptureTimeout);
  while (!(came("coordinator/restored") && came("coordinator/restored_expected")) &&
         ros::WallTime::now() < until)
    ros::WallDuration(0.01).sleep();
  EXPECT_TRUE(came("coordinator/restored")) << "no ~restored for this capture";
  EXPECT_TRUE(came("coordinator/restored_expected")) << "no ~restored_expected for this capture";
  ROS_INFO("exposure end -> restored %.1f ms (deblur %.1f ms), -> compare %.1f ms, compare %.1f ms",
           ms.exposure_end_to_restored, ms.deblur, ms.exposure_end_to_compare, ms.compare);
}

TEST_F(CaptureE2E, CancelMidCaptureLeavesTheStageAtRest) {
  std::string phase;
  ros::Time moving_since;  // when the coordinator first said "moving" (positioning is over)
  std::mutex m;
  client_->sendGoal(capture_goal("erfinv"), Client::SimpleDoneCallback(), Client::SimpleActiveCallback(),
                    [&](const CaptureFeedbackConstPtr& fb) {
                      std::lock_guard<std::mutex> l(m);
                      phase = fb->phase;
                      if (moving_since.isZero() && (phase == "moving" || phase == "exposing"))
                        moving_since = ros::Time::now();
                    });
  const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(30);
  for (;;) {
    {
      std::lock_guard<std::mutex> l(m);
      // a fifth into the move, as joint_states see it: only a joint state stamped after
      // "moving" counts (a late one from the positioning move back to x0 passes 54 mm too)
      if (!moving_since.isZero()) {
        std::lock_guard<std::mutex> lj(joints_mutex);
        if (!joints.empty() && joints.back().header.stamp > moving_since &&
            joints.back().position.at(0) * 1e3 >= 54.0)
          break;
      }
    }
    ASSERT_LT(ros::WallTime::now(), until) << "never saw the move get going";
    ros::WallDuration(0.005).sleep();
  }
  client_->cancelGoal();
  ASSERT_TRUE(client_->waitForResult(ros::Duration(30)));
  // The coordinator sends the result once the stop returned (the carriage at rest): every
  // joint state stamped after its receipt here is of the carriage at rest.
  const ros::Time result_at = ros::Time::now();
  EXPECT_EQ(client_->getState(), State::PREEMPTED);
  const auto result = client_->getResult();
  ASSERT_TRUE(result);
  EXPECT_FALSE(result->report.success);
  EXPECT_NE(result->report.message.find("cancel"), std::string::npos) << result->report.message;

  // At rest: 5 joint states stamped after the result say velocity 0, within the travel
  // (config/stage.yaml). By their stamps, not by how long this process waited.
  std::vector<sensor_msgs::JointState> after;
  const ros::WallTime rest_until = ros::WallTime::now() + ros::WallDuration(30);
  for (;;) {
    {
      std::lock_guard<std::mutex> l(joints_mutex);
      after.clear();
      for (const auto& j : joints)
        if (j.header.stamp > result_at) after.push_back(j);
    }
    if (after.size() >= 5) break;
    ASSERT_LT(ros::WallTime::now(), rest_until) << "only " << after.size() << " joint states after the result";
    ros::WallDuration(0.01).sleep();
  }
  for (const auto& j : after) {
    EXPECT_EQ(j.velocity.at(0), 0.0);
    EXPECT_GE(j.position.at(0), 0.0);
    EXPECT_LE(j.position.at(0), 0.120);
  }
  const double x = after.back().position.at(0) * 1e3;
  EXPECT_GT(x, 50.0) << "the carriage should have left x0 before the cancel";
  EXPECT_LT(x, 70.0) << "the cancel should have stopped it before xf";
}

TEST_F(CaptureE2E, GoalWhileBusyIsRejected) {
  // The second client connects before the first goal goes: its goal then follows the first's
  // ACTIVE within milliseconds, not a connection set-up, of a capture that lasts seconds.
  Client second("coordinator/capture", true);
  ASSERT_TRUE(second.waitForServer(ros::Duration(30)));
  client_->sendGoal(capture_goal("linear", false));
  const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(10);
  while (client_->getState() != State::ACTIVE) {
    ASSERT_LT(ros::WallTime::now(), until) << "first goal never became active";
    ros::WallDuration(0.005).sleep();
  }
  second.sendGoal(capture_goal("erfinv", false));
  ASSERT_TRUE(second.waitForResult(ros::Duration(10)));
  EXPECT_EQ(second.getState(), State::REJECTED);
  const auto rejected = second.getResult();
  ASSERT_TRUE(rejected);
  EXPECT_FALSE(rejected->report.success);
  EXPECT_NE(rejected->report.message.find("already running"), std::string::npos)
      << rejected->report.message;
  ASSERT_TRUE(client_->waitForResult(ros::Duration(kCaptureTimeout)));
  EXPECT_EQ(client_->getState(), State::SUCCEEDED) << client_->getResult()->report.message;
}

TEST_F(CaptureE2E, TwentyCapturesInARowWithoutFailureOrMemoryGrowth) {
  const char* profiles[] = {"erfinv", "linear", "parabolic", "dwell"};
  double rss_begin = NAN;
  for (int i = 0; i < 20; ++i) {
    const CaptureReport r = capture(*client_, capture_goal(profiles[i % 4]));
    ASSERT_TRUE(r.success) << "capture " << i + 1 << " (" << profiles[i % 4] << "): " << r.message;
    if (i == 2) rss_begin = rss_kb("/erfinv_manager");
  }
  const double rss_end = rss_kb("/erfinv_manager");
  ASSERT_TRUE(std::isfinite(rss_begin) && std::isfinite(rss_end)) << "no VmRSS of /erfinv_manager";
  const double growth_mb = (rss_end - rss_begin) / 1024.0;
  ROS_INFO("manager VmRSS after capture 3: %.1f MB, after 20: %.1f MB (growth %.1f MB)",
           rss_begin / 1024.0, rss_end / 1024.0, growth_mb);
#if defined(__SANITIZE_ADDRESS__)
  // scripts/test --sanitize: ASan holds freed blocks in its quarantine (256 MB by default), so
  // the manager's RSS grows with what it frees (21 MB over these captures once): the captures
  // are checked there, the memory bound in the normal build.
  return;
#endif
  EXPECT_LE(growth_mb, kAllowedRssGrowthMb);
}

}  // namespace
