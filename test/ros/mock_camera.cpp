// rostest: one capture through the mock camera yields exactly one long exposure, stamped at the
// trigger time (the ExposureEvent's start, within 1 us: the camera copies the stamp), plus
// camera_info, latent view and exposure echo, and the expected number of stream frames at the
// configured rate (spacing 1/rate within 1 us), all within the window +- margin, from the
// tracking camera (its own topic, sensor size, frame_id and intrinsics).
//   1. Synthetic stage: a planned move (core planner, Table I) published as the executed motion
//      with its exposure event, as the stage driver does after a move.
//   2. The stage driver on the mock STR4 in the same manager: an ExecuteTrajectory goal; the
//      trigger the driver reports is also checked against the plan's exposure start (0.1 s: only
//      a wrong clock mapping; the trigger's lateness on the loaded VM reaches tens of ms). The
//      driver sends its simulated carriage up to just past the exposure mid-move
//      (~exposed_ground_truth: its samples end before the move does, its exposure window is the
//      final one's, it comes before ~executed), and the camera renders the exposure from it.
//   3. Synthetic slices at real pace: the move's motion sent as stage_driver/motion_slice (the
//      launch remaps it to ~ground_truth_slice as mock_capture.launch does) every 5 ms as the
//      move's clock passes, the event and the early motion at the exposure end + 10 ms, the
//      whole motion at the move's end: every stream frame once, in order, bit-identical to the
//      burst rendering of the same motion (CaptureRenderer, in this process), published before
//      the whole motion came; how late each came after its exposure end is printed (p50, p99),
//      not asserted.
//      Slices of 5 ms (the stage's default period) and of 1 ms: a frame waits for the slice that
//      reaches its exposure end, up to one slice period. Then the diagnostics' "slices" key says
//      how the receiver and the manager's network thread run (both started).
#include "erfinv_stage/ros/conversions.hpp"

#include <actionlib/client/simple_action_client.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/topic.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/imaging/capture_renderer.hpp"
#include "erfinv_stage/ros/image_conversions.hpp"
#include "erfinv_stage/ros/mock_camera_params.hpp"
#include "erfinv_stage/ros/ros_time.hpp"
#include "erfinv_stage/timing/lateness_stats.hpp"
#include "short_capture.hpp"

using namespace erfinv_stage;

namespace {

constexpr double kStampTolerance = 1e-6;  // s: the camera copies the trigger stamp

struct Received {
  std::mutex m;
  std::vector<sensor_msgs::Image> images, stream, latent;
  std::vector<ros::Time> stream_received;  // ROS time at each stream frame's receipt
  std::vector<sensor_msgs::CameraInfo> infos, stream_infos;
  std::vector<ExposureEvent> exposures, driver_exposures;
  std::vector<StageTrajectory> driver_executed, driver_commanded, driver_exposed, driver_truth, driver_slices;
  std::map<std::string, std::vector<long>> order;  // topic -> receipt numbers of its messages
  long received = 0;
  void clear() {
    std::lock_guard<std::mutex> lock(m);
    images.clear(), stream.clear(), stream_received.clear(), latent.clear(), infos.clear(), stream_infos.clear();
    exposures.clear(), driver_exposures.clear(), driver_executed.clear(), driver_commanded.clear();
    driver_exposed.clear(), driver_truth.clear(), driver_slices.clear(), order.clear();
  }
  long first(const std::string& topic) {
    const auto it = order.find(topic);
    return it == order.end() || it->second.empty() ? -1 : it->second.front();
  }
};

Received rec;
std::vector<ros::Subscriber> subs;

template <class M>
void subscribe(ros::NodeHandle& nh, const std::string& topic, std::vector<M>& into, int queue) {
  subs.push_back(nh.subscribe<M>(topic, queue, [&into, topic](const boost::shared_ptr<const M>& m) {
    std::lock_guard<std::mutex> lock(rec.m);
    into.push_back(*m);
    rec.order[topic].push_back(rec.received++);
  }));
}

double param(const std::string& name) {
  double v = NAN;
  EXPECT_TRUE(ros::param::get("/mock_camera/" + name, v)) << name;
  return v;
}

// Waits for the camera's exposure echo (published last), then a second more for anything extra.
void wait_for_capture(double timeout) {
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok() && ros::WallTime::now() < deadline) {
    {
      std::lock_guard<std::mutex> lock(rec.m);
      if (!rec.exposures.empty()) break;
    }
    ros::WallDuration(0.05).sleep();
  }
  ros::WallDuration(1.0).sleep();
}

// The trigger of `plan` as the stage driver reports it, on the time base of `motion` (stamp = t 0).
ExposureEvent planned_exposure(const CapturePlan& plan, const StageTrajectory& motion) {
  ExposureEvent ev;
  ev.trajectory_id = motion.trajectory_id;
  ev.start = motion.header.stamp + ros::Duration(plan.exposure_start);
  ev.end = motion.header.stamp + ros::Duration(plan.exposure_end);
  ev.mid = motion.header.stamp + ros::Duration(plan.t_center);
  ev.header.stamp = ev.start;
  ev.x_start = plan.move.state(plan.exposure_start).x;
  ev.x_end = plan.move.state(plan.exposure_end).x;
  return ev;
}

// Everything the camera published for one capture (executed motion + its trigger). With motion
// slices the stream's window is theirs (the planned trigger window + latency), else the event's.
void check_capture(const StageTrajectory& executed, const ExposureEvent& ev,
                   const StageTrajectory* first_slice = nullptr) {
  std::lock_guard<std::mutex> lock(rec.m);
  ASSERT_EQ(rec.exposures.size(), 1u) << "no capture rendered (or more than one)";
  EXPECT_EQ(rec.exposures[0].trajectory_id, ev.trajectory_id);
  EXPECT_EQ(rec.exposures[0].header.stamp, ev.start);

  // Exactly one long exposure, stamped at the trigger time.
  ASSERT_EQ(rec.images.size(), 1u);
  const sensor_msgs::Image& img = rec.images[0];
  EXPECT_NEAR((img.header.stamp - ev.start).toSec(), 0.0, kStampTolerance);
  EXPECT_EQ(img.header.frame_id, "camera");
  EXPECT_EQ(img.encoding, "mono16");
  EXPECT_EQ(img.width, 320u);
  EXPECT_EQ(img.height, 240u);
  ASSERT_EQ(rec.infos.size(), 1u);
  EXPECT_EQ(rec.infos[0].header.stamp, img.header.stamp);
  EXPECT_NEAR(rec.infos[0].K[0], param("focal_length_px"), 1e-9);
  ASSERT_EQ(rec.latent.size(), 1u);
  EXPECT_EQ(rec.latent[0].encoding, "32FC1");
  EXPECT_EQ(rec.latent[0].header.stamp, img.header.stamp);

  // (The echo is published after the exposure and the last frame, MockCaptureEcho; across
  // topics the order of receipt is not defined over TCP, so it is not checked here.)
  ASSERT_FALSE(rec.stream.empty());

  // The stream: frames every 1/rate over the window +- margin (within the move).
  const double rate = param("stream_rate"), margin = param("stream_margin");
  const double t_begin = first_slice ? first_slice->exposure_start : (ev.start - executed.header.stamp).toSec();
  const double t_end = first_slice ? first_slice->exposure_end : (ev.end - executed.header.stamp).toSec();
  const double a = std::max(executed.t.front(), t_begin - margin);
  const double b = std::min(executed.t.back(), t_end + margin);
  const auto expected = static_cast<std::size_t>(std::floor((b - a) * rate + 1e-9)) + 1;
  EXPECT_EQ(rec.stream.size(), expected) << "window [" << a << ", " << b << "] s at " << rate << " Hz";
  EXPECT_EQ(rec.stream_infos.size(), rec.stream.size());
  for (std::size_t k = 0; k < rec.stream.size(); ++k) {
    const double t = (rec.stream[k].header.stamp - executed.header.stamp).toSec();
    EXPECT_NEAR(t, a + k / rate, kStampTolerance) << "frame " << k;
    // The tracking camera's own sensor, frame and intrinsics (second_camera), not the capture camera's.
    EXPECT_EQ(rec.stream[k].width, static_cast<unsigned>(param("tracking_camera/sensor_width")));
    EXPECT_EQ(rec.stream[k].height, static_cast<unsigned>(param("tracking_camera/sensor_height")));
    EXPECT_EQ(rec.stream[k].header.frame_id, "tracking_camera");
    EXPECT_EQ(rec.stream[k].encoding, "mono8");
  }
  if (!rec.stream_infos.empty()) {
    const sensor_msgs::CameraInfo& ti = rec.stream_infos.front();
    EXPECT_NEAR(ti.K[0], param("tracking_camera/focal_length_px"), 1e-9);
    EXPECT_NEAR(ti.K[4], param("tracking_camera/focal_length_y_px"), 1e-9);
    EXPECT_NEAR(ti.K[2], param("tracking_camera/principal_x"), 1e-9);
    EXPECT_NEAR(ti.K[5], param("tracking_camera/principal_y"), 1e-9);
    EXPECT_EQ(ti.width, static_cast<unsigned>(param("tracking_camera/sensor_width")));
    EXPECT_NE(ti.K[0], rec.infos.empty() ? 0.0 : rec.infos[0].K[0]) << "the capture camera's intrinsics";
  }
}

class MockCameraTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ros::NodeHandle nh;
    subscribe(nh, "camera/image_raw", rec.images, 10);
    subscribe(nh, "camera/camera_info", rec.infos, 10);
    subs.push_back(nh.subscribe<sensor_msgs::Image>(
        "tracking_camera/image_raw", 5000,
        boost::function<void(const sensor_msgs::Image::ConstPtr&)>([](const sensor_msgs::Image::ConstPtr& m) {
          const ros::Time now = ros::Time::now();
          std::lock_guard<std::mutex> lock(rec.m);
          rec.stream.push_back(*m);
          rec.stream_received.push_back(now);
          rec.order["tracking_camera/image_raw"].push_back(rec.received++);
        })));
    subscribe(nh, "tracking_camera/camera_info", rec.stream_infos, 5000);
    subscribe(nh, "camera/latent", rec.latent, 10);
    subscribe(nh, "camera/exposure", rec.exposures, 10);
    subscribe(nh, "stage_driver/exposure", rec.driver_exposures, 10);
    subscribe(nh, "stage_driver/executed", rec.driver_executed, 10);
    subscribe(nh, "stage_driver/commanded", rec.driver_commanded, 10);
    subscribe(nh, "stage_driver/exposed_ground_truth", rec.driver_exposed, 10);
    subscribe(nh, "stage_driver/ground_truth", rec.driver_truth, 10);
    subscribe(nh, "stage_driver/ground_truth_slice", rec.driver_slices, 2000);
    // Wait for the camera to be connected.
    const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(20.0);
    while (ros::ok() && ros::WallTime::now() < give_up &&
           (subs[0].getNumPublishers() == 0 || subs[2].getNumPublishers() == 0 ||
            subs[5].getNumPublishers() == 0))
      ros::WallDuration(0.05).sleep();
  }
};

TEST_F(MockCameraTest, SyntheticCaptureYieldsOneExposureAndTheStream) {
  ros::NodeHandle nh;
  ros::Publisher exposure_pub = nh.advertise<ExposureEvent>("stage_driver/exposure", 10);
  ros::Publisher executed_pub = nh.advertise<StageTrajectory>("stage_driver/executed", 10);
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(20.0);
  while (ros::ok() && ros::WallTime::now() < give_up &&
         (exposure_pub.getNumSubscribers() < 2 || executed_pub.getNumSubscribers() < 2))
    ros::WallDuration(0.05).sleep();  // the camera and our own recorder
  ASSERT_GE(exposure_pub.getNumSubscribers(), 2u) << "mock camera not subscribed";
  rec.clear();

  // A Table I capture (v_e = 50 mm/s), executed as planned.
  CaptureRequest req;
  req.profile.name = "erfinv";
  req.profile.entry_speed = 50.0;
  req.limits.v_max = 250.0;
  req.limits.a_max = 20000.0;
  const CapturePlan plan = plan_capture(req);
  StageTrajectory executed = to_msg(plan, 0.001, "mock-camera-synthetic");
  executed.kind = StageTrajectory::KIND_EXECUTED;
  executed.header.stamp = ros::Time::now();
  const ExposureEvent ev = planned_exposure(plan, executed);
  exposure_pub.publish(ev);  // the trigger comes first, the executed motion when the move ends
  executed_pub.publish(executed);
  wait_for_capture(40.0);
  check_capture(executed, ev);
}

TEST_F(MockCameraTest, CaptureOnTheMockStageDriver) {
  actionlib::SimpleActionClient<ExecuteTrajectoryAction> client("stage_driver/execute", true);
  ASSERT_TRUE(client.waitForServer(ros::Duration(30.0))) << "no stage driver";
  rec.clear();
  const CapturePlan plan = plan_capture(short_capture());
  ExecuteTrajectoryGoal goal;
  goal.trajectory = to_msg(plan, 0.002, "mock-camera-driver");
  goal.trajectory.header.frame_id = "stage_base";
  client.sendGoal(goal);
  ASSERT_TRUE(client.waitForResult(ros::Duration(20.0)));
  ASSERT_EQ(client.getState(), actionlib::SimpleClientGoalState::SUCCEEDED)
      << client.getState().getText();
  wait_for_capture(30.0);
  StageTrajectory executed, commanded, exposed, truth;
  ExposureEvent ev;
  long exposed_at = -1, executed_at = -1;
  {
    std::lock_guard<std::mutex> lock(rec.m);
    ASSERT_EQ(rec.driver_executed.size(), 1u);
    ASSERT_EQ(rec.driver_exposures.size(), 1u) << "the exposure event once (mid-move, not again)";
    ASSERT_EQ(rec.driver_commanded.size(), 1u);
    ASSERT_EQ(rec.driver_exposed.size(), 1u) << "no mid-move ground truth";
    ASSERT_EQ(rec.driver_truth.size(), 1u);
    executed = rec.driver_executed[0];
    commanded = rec.driver_commanded[0];
    ev = rec.driver_exposures[0];
    exposed = rec.driver_exposed[0];
    truth = rec.driver_truth[0];
    exposed_at = rec.first("stage_driver/exposed_ground_truth");
    executed_at = rec.first("stage_driver/executed");
  }
  // Mid-move: sent before the move's end, cut before the move's end but past the exposure, with
  // the final ground truth's exposure window and stamp base.
  EXPECT_LT(exposed_at, executed_at) << "the mid-move ground truth must come before ~executed";
  EXPECT_EQ(exposed.trajectory_id, commanded.trajectory_id);
  EXPECT_EQ(exposed.header.stamp, truth.header.stamp);
  EXPECT_DOUBLE_EQ(exposed.exposure_start, truth.exposure_start);
  EXPECT_DOUBLE_EQ(exposed.exposure_end, truth.exposure_end);
  ASSERT_FALSE(exposed.t.empty());
  EXPECT_GE(exposed.t.back(), exposed.exposure_end);
  EXPECT_LT(exposed.t.back(), plan.t_final) << "not cut mid-move";
  EXPECT_NEAR((ev.start - commanded.header.stamp).toSec(), truth.exposure_start, 1e-8)
      << "no trigger latency: the event's start is the sensor's";
  // The driver's trigger against the plan (the camera image is stamped with that trigger, 1 us).
  // The trigger's own lateness is the driver's business; on the loaded 2-core VM it reaches
  // tens of ms, so only a gross mismatch (wrong clock mapping) is checked here: 0.1 s.
  EXPECT_NEAR((ev.start - commanded.header.stamp).toSec(), plan.exposure_start, 0.1);
  std::optional<StageTrajectory> first_slice;  // the stage's slices, once it sends them
  {
    std::lock_guard<std::mutex> lock(rec.m);
    if (!rec.driver_slices.empty()) first_slice = rec.driver_slices.front();
  }
  check_capture(executed, ev, first_slice ? &*first_slice : nullptr);
}

// Sleeps until ROS time `t`.
void sleep_until(const ros::Time& t) {
  const double left = (t - ros::Time::now()).toSec();
  if (left > 0) ros::WallDuration(left).sleep();
}

void slices_at_real_pace(std::size_t samples_per_slice) {
  ros::NodeHandle nh;
  ros::Publisher exposure_pub = nh.advertise<ExposureEvent>("stage_driver/exposure", 10);
  ros::Publisher executed_pub = nh.advertise<StageTrajectory>("stage_driver/executed", 10);
  ros::Publisher exposed_pub = nh.advertise<StageTrajectory>("stage_driver/exposed_ground_truth", 10);
  ros::Publisher slice_pub = nh.advertise<StageTrajectory>("stage_driver/ground_truth_slice", 400);
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(20.0);
  while (ros::ok() && ros::WallTime::now() < give_up &&
         (exposure_pub.getNumSubscribers() < 2 || executed_pub.getNumSubscribers() < 2 ||
          slice_pub.getNumSubscribers() < 1 || exposed_pub.getNumSubscribers() < 2))
    ros::WallDuration(0.05).sleep();
  ASSERT_GE(slice_pub.getNumSubscribers(), 1u) << "mock camera not subscribed to the slices";
  rec.clear();

  const CapturePlan plan = plan_capture(short_capture());
  StageTrajectory whole = to_msg(plan, 0.001, "mock-camera-slices-" + std::to_string(samples_per_slice));
  whole.kind = StageTrajectory::KIND_EXECUTED;
  whole.header.stamp = ros::Time::now() + ros::Duration(0.3);  // t = 0 of the move
  const ExposureEvent ev = planned_exposure(plan, whole);
  StageTrajectory exposed = whole;  // up to 60 ms past the exposure, as the stage sends it
  const auto cut = static_cast<std::size_t>(std::lower_bound(whole.t.begin(), whole.t.end(),
                                                             whole.exposure_end + 0.06) - whole.t.begin());
  exposed.t.resize(cut), exposed.x.resize(cut), exposed.v.resize(cut), exposed.a.resize(cut);

  // Slices of n samples (n ms), each sent when the move's clock passes its last sample.
  bool event_sent = false;
  for (std::size_t i0 = 0; i0 + 1 < whole.t.size(); i0 += samples_per_slice) {
    const std::size_t i1 = std::min(i0 + samples_per_slice, whole.t.size() - 1);
    StageTrajectory slice = whole;
    slice.t.assign(whole.t.begin() + i0, whole.t.begin() + i1 + 1);
    slice.x.assign(whole.x.begin() + i0, whole.x.begin() + i1 + 1);
    slice.v.assign(whole.v.begin() + i0, whole.v.begin() + i1 + 1);
    slice.a.assign(whole.a.begin() + i0, whole.a.begin() + i1 + 1);
    sleep_until(whole.header.stamp + ros::Duration(slice.t.back()));
    slice_pub.publish(slice);
    if (!event_sent && slice.t.back() >= whole.exposure_end + 0.01) {
      exposure_pub.publish(ev);
      exposed_pub.publish(exposed);
      event_sent = true;
    }
  }
  std::size_t before_whole = 0;
  {
    std::lock_guard<std::mutex> lock(rec.m);
    before_whole = rec.stream.size();
  }
  executed_pub.publish(whole);
  wait_for_capture(30.0);
  check_capture(whole, ev);

  // The burst over the same motion, rendered here with the camera's own parameters.
  const MockCameraParams p = load_mock_camera_params(ros::NodeHandle("/mock_camera"));
  const CaptureRenderer burst(p.scene, p.settings, SampledMotion(whole.t, whole.x), whole.exposure_start,
                              whole.exposure_end, whole.spec.x_eps, whole.trajectory_id);
  const std::vector<double> times = burst.stream_times();
  std::lock_guard<std::mutex> lock(rec.m);
  ASSERT_EQ(rec.stream.size(), times.size());
  std::vector<std::int64_t> late_ns;
  cv::Mat frame;
  for (std::size_t k = 0; k < times.size(); ++k) {
    const sensor_msgs::Image& got = rec.stream[k];
    EXPECT_EQ(got.header.stamp, ros_time_at(whole.header.stamp, times[k], "t")) << "frame " << k;
    burst.stream_frame(k, times[k], -1, frame);
    const sensor_msgs::ImagePtr want = float_to_image(frame, got.header, p.tracking_encoding);
    EXPECT_TRUE(want->data == got.data) << "frame " << k << " differs from the burst's";
    const ros::Time end = ros_time_at(whole.header.stamp, times[k] + p.settings.stream_exposure / 2, "end");
    late_ns.push_back((rec.stream_received[k] - end).toNSec());
  }
  const LatenessStats late = lateness_stats(late_ns, 5000);
  std::printf("[ INFO ] %zu stream frames from %zu ms slices at real pace (%zu in before the move's end), "
              "received here - exposure end: p50 %.2f ms, p99 %.2f ms, max %.2f ms, %llu over 5 ms\n",
              times.size(), samples_per_slice, before_whole, late.p50_us * 1e-3, late.p99_us * 1e-3, late.max_us * 1e-3,
              static_cast<unsigned long long>(late.over_threshold));
}

TEST_F(MockCameraTest, SlicesAtRealPaceGiveEveryFrameOnceEqualToTheBurst) {
  for (const std::size_t n : {5u, 1u}) {
    SCOPED_TRACE("slices of " + std::to_string(n) + " samples");
    slices_at_real_pace(n);
  }
  // The slices' receive path has started both threads (at real-time priority where permitted:
  // the diagnostics say which, not asserted) after those slices.
  std::string slices;
  ros::NodeHandle nh;
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(10.0);
  while (ros::ok() && slices.empty() && ros::WallTime::now() < give_up) {
    const auto diag = ros::topic::waitForMessage<diagnostic_msgs::DiagnosticArray>("/diagnostics", nh, ros::Duration(2.0));
    if (!diag) continue;
    for (const auto& st : diag->status)
      if (st.name.find("mock camera") != std::string::npos)
        for (const auto& kv : st.values)
          if (kv.key == "slices") slices = kv.value;
  }
  std::printf("mock camera diagnostics, slices: %s\n", slices.c_str());
  EXPECT_EQ(slices.rfind("receiver: ", 0), 0u) << slices;
  EXPECT_NE(slices.find("; network thread: "), std::string::npos) << slices;
  EXPECT_EQ(slices.find("pending"), std::string::npos) << slices;
  EXPECT_EQ(slices.find("starting"), std::string::npos) << slices;
}

}  // namespace
