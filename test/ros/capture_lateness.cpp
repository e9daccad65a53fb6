// rostest: a move aborted for lateness ends the capture with a report that says so and gives the
// figures, and the coordinator retries it (test/capture_lateness.test):
//   1. one injected 60 ms hiccup (mock/hiccup_us) aborts the first move; the capture is retried
//      and succeeds: attempts >= 2, retries[0] says "aborted for lateness" with p99, max and
//      abort_lateness_us, the message says RETRIED;
//   2. with abort_lateness_us 0.001 every move is aborted: the first attempt is retried (its
//      figures in retries[0]), the retry's move back to x0 is aborted too, tried again
//      (retries[1]), aborted again, and ends the capture with the driver's reason;
//      timing.aborted_late is set.
// Each attempt is planned afresh (a trajectory id of its own: the mock camera and the motion
// estimator key their work by it).
#include "erfinv_stage/ros/messages.hpp"

#include <actionlib/client/simple_action_client.h>
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <string>

using namespace erfinv_stage;
using Client = actionlib::SimpleActionClient<CaptureAction>;

namespace {

CaptureGoal short_capture() {
  CaptureGoal g;
  g.spec.profile = "erfinv";
  g.spec.x0 = 0;  // where the mock starts: the first move is the capture's
  g.spec.xf = 20;
  g.spec.x_eps = 10;
  g.spec.tau = 0.5;
  g.spec.gamma = 3;
  g.spec.entry_speed = 50;
  g.refine_psf = false;
  g.iterations = 5;
  return g;
}

CaptureReport capture(const std::string& action) {
  Client client(action, true);
  EXPECT_TRUE(client.waitForServer(ros::Duration(90))) << action << " is not up";
  client.sendGoal(short_capture());
  EXPECT_TRUE(client.waitForResult(ros::Duration(120))) << action << ": no result within 120 s";
  const auto result = client.getResult();
  return result ? result->report : CaptureReport();
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(CaptureLateness, AHiccupAbortsTheMoveAndTheRetrySucceeds) {
  const CaptureReport r = capture("coordinator/capture");
  ASSERT_TRUE(r.success) << r.message;
  ASSERT_GE(r.attempts, 2u) << "the hiccup did not abort the first move: " << r.message;
  ASSERT_EQ(r.retries.size(), r.attempts - 1);
  const std::string& first = r.retries.front();
  EXPECT_TRUE(has(first, "attempt 1 aborted for lateness")) << first;
  EXPECT_TRUE(has(first, "lateness p99 ")) << first;
  EXPECT_TRUE(has(first, "abort_lateness_us 20000")) << first;
  EXPECT_TRUE(has(first, "beyond abort_lateness_us")) << first;  // the driver's own reason
  EXPECT_TRUE(has(r.message, "RETRIED")) << r.message;
  EXPECT_FALSE(r.timing.aborted_late);  // the move that counted
  ROS_INFO("retried capture: %s", r.message.c_str());
}

TEST(CaptureLateness, EveryMoveLateFailsAfterTheRetryWithTheFigures) {
  const CaptureReport r = capture("tight/coordinator/capture");
  ASSERT_FALSE(r.success);
  // The retry begins with the move back to x0, which is late too: it is tried again (as often
  // as a capture move), late again, and the capture ends there.
  EXPECT_EQ(r.attempts, 2u) << r.message;
  ASSERT_EQ(r.retries.size(), 2u) << r.message;
  const std::string& first = r.retries.front();
  EXPECT_TRUE(has(first, "attempt 1 aborted for lateness (lateness p99 ")) << first;
  EXPECT_TRUE(has(first, "abort_lateness_us 0.001")) << first;
  EXPECT_TRUE(has(r.retries[1], "positioning to x0, attempt 1 aborted for lateness")) << r.retries[1];
  EXPECT_TRUE(has(r.message, "positioning to x0, attempt 2 aborted for lateness")) << r.message;
  EXPECT_TRUE(has(r.message, "beyond abort_lateness_us")) << r.message;
  EXPECT_TRUE(r.timing.aborted_late);
  EXPECT_GT(r.timing.max_us, 0.001);
  EXPECT_GT(r.timing.edges, 0u);
  ROS_INFO("failed capture: %s", r.message.c_str());
}

}  // namespace
