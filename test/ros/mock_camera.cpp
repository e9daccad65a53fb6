// rostest: one capture through the mock camera yields exactly one long exposure, stamped at the
// trigger time (the ExposureEvent's start, within 1 us: the camera copies the stamp), plus
// camera_info, latent view and exposure echo, and the expected number of stream frames at the
// configured rate (spacing 1/rate within 1 us), all within the window +- margin.
// The stage is simulated here: a planned move (core planner, Table I) is published as the
// executed motion with its exposure event, as the stage driver does after a move.
#include "erfinv_stage/ros/conversions.hpp"  // first: see ros/messages.hpp

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include <cmath>
#include <mutex>
#include <vector>

#include "erfinv_stage/capture_planner.hpp"

using namespace erfinv_stage;

namespace {

struct Received {
  std::mutex m;
  std::vector<sensor_msgs::Image> images, stream, latent;
  std::vector<sensor_msgs::CameraInfo> infos, stream_infos;
  std::vector<ExposureEvent> exposures;
};

template <class M>
void keep(Received& r, std::vector<M>& into, const M& msg) {
  std::lock_guard<std::mutex> lock(r.m);
  into.push_back(msg);
}

double param(const std::string& name) {
  double v = NAN;
  EXPECT_TRUE(ros::param::get("/mock_camera/" + name, v)) << name;
  return v;
}

}  // namespace

TEST(MockCamera, OneCaptureYieldsOneExposureAndTheStream) {
  ros::NodeHandle nh;
  Received r;
  auto s1 = nh.subscribe<sensor_msgs::Image>("camera/image_raw", 10,
                                              [&](const sensor_msgs::ImageConstPtr& m) { keep(r, r.images, *m); });
  auto s2 = nh.subscribe<sensor_msgs::CameraInfo>(
      "camera/camera_info", 10, [&](const sensor_msgs::CameraInfoConstPtr& m) { keep(r, r.infos, *m); });
  auto s3 = nh.subscribe<sensor_msgs::Image>("stream/image_raw", 5000,
                                              [&](const sensor_msgs::ImageConstPtr& m) { keep(r, r.stream, *m); });
  auto s4 = nh.subscribe<sensor_msgs::CameraInfo>(
      "stream/camera_info", 5000, [&](const sensor_msgs::CameraInfoConstPtr& m) { keep(r, r.stream_infos, *m); });
  auto s5 = nh.subscribe<sensor_msgs::Image>("camera/latent", 10,
                                              [&](const sensor_msgs::ImageConstPtr& m) { keep(r, r.latent, *m); });
  auto s6 = nh.subscribe<ExposureEvent>("camera/exposure", 10,
                                         [&](const ExposureEvent::ConstPtr& m) { keep(r, r.exposures, *m); });
  ros::Publisher exposure_pub = nh.advertise<ExposureEvent>("stage_driver/exposure", 10);
  ros::Publisher executed_pub = nh.advertise<StageTrajectory>("stage_driver/executed", 10);

  // Wait for the camera (and our subscriptions) to be connected.
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(20.0);
  while (ros::ok() && ros::WallTime::now() < give_up &&
         (exposure_pub.getNumSubscribers() == 0 || executed_pub.getNumSubscribers() == 0 ||
          s1.getNumPublishers() == 0 || s3.getNumPublishers() == 0 || s6.getNumPublishers() == 0))
    ros::WallDuration(0.05).sleep();
  ASSERT_GT(exposure_pub.getNumSubscribers(), 0u) << "mock camera not subscribed";
  ASSERT_GT(s3.getNumPublishers(), 0u) << "no stream publisher";

  // A Table I capture (v_e = 50 mm/s), executed as planned.
  CaptureRequest req;
  req.profile.name = "erfinv";
  req.profile.entry_speed = 50.0;
  req.limits.v_max = 250.0;
  req.limits.a_max = 20000.0;
  const CapturePlan plan = plan_capture(req);
  StageTrajectory executed = to_msg(plan, 0.001, "mock-camera-test-1");
  executed.kind = StageTrajectory::KIND_EXECUTED;
  executed.header.stamp = ros::Time::now();
  ExposureEvent ev;
  ev.trajectory_id = executed.trajectory_id;
  ev.start = executed.header.stamp + ros::Duration(plan.exposure_start);
  ev.end = executed.header.stamp + ros::Duration(plan.exposure_end);
  ev.mid = executed.header.stamp + ros::Duration(plan.t_center);
  ev.header.stamp = ev.start;
  ev.x_start = plan.move.state(plan.exposure_start).x;
  ev.x_end = plan.move.state(plan.exposure_end).x;
  exposure_pub.publish(ev);  // the trigger comes first, the executed motion when the move ends
  executed_pub.publish(executed);

  // camera/exposure is published last; then wait a little for anything extra.
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(40.0);
  while (ros::ok() && ros::WallTime::now() < deadline) {
    {
      std::lock_guard<std::mutex> lock(r.m);
      if (!r.exposures.empty()) break;
    }
    ros::WallDuration(0.05).sleep();
  }
  ros::WallDuration(1.0).sleep();

  std::lock_guard<std::mutex> lock(r.m);
  ASSERT_EQ(r.exposures.size(), 1u) << "no capture rendered";
  EXPECT_EQ(r.exposures[0].trajectory_id, ev.trajectory_id);
  EXPECT_EQ(r.exposures[0].header.stamp, ev.start);

  // Exactly one long exposure, stamped at the trigger time.
  ASSERT_EQ(r.images.size(), 1u);
  const sensor_msgs::Image& img = r.images[0];
  const double kStampTolerance = 1e-6;  // s: the camera copies the trigger stamp
  EXPECT_NEAR((img.header.stamp - ev.start).toSec(), 0.0, kStampTolerance);
  EXPECT_EQ(img.header.frame_id, "camera");
  EXPECT_EQ(img.encoding, "mono16");
  EXPECT_EQ(img.width, 320u);
  EXPECT_EQ(img.height, 240u);
  ASSERT_EQ(r.infos.size(), 1u);
  EXPECT_EQ(r.infos[0].header.stamp, img.header.stamp);
  EXPECT_NEAR(r.infos[0].K[0], param("focal_length_px"), 1e-9);
  ASSERT_EQ(r.latent.size(), 1u);
  EXPECT_EQ(r.latent[0].encoding, "32FC1");
  EXPECT_EQ(r.latent[0].header.stamp, img.header.stamp);

  // The stream: frames every 1/rate over the window +- margin (within the move).
  const double rate = param("stream_rate"), margin = param("stream_margin");
  const double a = std::max(executed.t.front(), plan.exposure_start - margin);
  const double b = std::min(executed.t.back(), plan.exposure_end + margin);
  const std::size_t expected = static_cast<std::size_t>(std::floor((b - a) * rate + 1e-9)) + 1;
  EXPECT_EQ(r.stream.size(), expected) << "window [" << a << ", " << b << "] s at " << rate << " Hz";
  EXPECT_EQ(r.stream_infos.size(), r.stream.size());
  for (std::size_t k = 0; k < r.stream.size(); ++k) {
    const double t = (r.stream[k].header.stamp - executed.header.stamp).toSec();
    EXPECT_NEAR(t, a + k / rate, kStampTolerance) << "frame " << k;
    EXPECT_EQ(r.stream[k].width, 320u);
  }
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "mock_camera_test");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
