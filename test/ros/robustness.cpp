// rostest (test/robustness.test), issue 13: one bad message must never take the stage down, and
// stop means stop. Against the whole mock stack in one nodelet manager:
//   1. every subscribed topic, service and action of every nodelet gets bad messages (the
//      issue's 1e300 StageTrajectory first); the manager keeps its pid, and a normal capture
//      succeeds afterwards;
//   2. ~stop, ~disable, an action cancel and a coordinator cancel interrupt a move (move_to
//      included) with a stop ramp, at rest short of the target; the times are printed, never
//      asserted (a loaded VM); a move_to at 1e-9 mm/s is refused naming max_move_duration;
//   3. a capture goal out of bounds is rejected; a cancel during deblurring ends RL early;
//   4. a client that stops its heartbeat mid-move has the move stopped; a driver started with
//      its position unknown refuses moves until ~assert_position;
//   5. the e-stop input (the mock's simulated button, ~mock/estop) stops a move_to and latches
//      the driver: moves and ~reset are refused while it is pressed, ~reset clears it after.
#include "erfinv_stage/ros/conversions.hpp"

#include <actionlib/client/simple_action_client.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Bool.h>
#include <std_msgs/Empty.h>
#include <std_srvs/Trigger.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <future>
#include <limits>
#include <mutex>
#include <string>
#include <thread>

#include "issue_13_messages.hpp"
#include "node_pid.hpp"
#include "persistent_services.hpp"

using namespace erfinv_stage;
using CaptureClient = actionlib::SimpleActionClient<CaptureAction>;
using ExecuteClient = actionlib::SimpleActionClient<ExecuteTrajectoryAction>;
using State = actionlib::SimpleClientGoalState;
using SteadyClock = std::chrono::steady_clock;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr const char* kManager = "/erfinv_manager";
constexpr const char* kSaveRoot = "/tmp/erfinv_robustness_rostest";

double seconds_since(SteadyClock::time_point t0) {
  return std::chrono::duration<double>(SteadyClock::now() - t0).count();
}

// The last joint state of a joint_states topic.
struct JointWatch {
  std::mutex m;
  double x = kNaN, v = kNaN;
  int count = 0;
  void on(const sensor_msgs::JointState::ConstPtr& js) {
    std::lock_guard<std::mutex> l(m);
    if (js->position.empty()) return;
    x = js->position[0] / kMetresPerMm;
    v = js->velocity.empty() ? 0.0 : js->velocity[0] / kMetresPerMm;
    ++count;
  }
  double position() {
    std::lock_guard<std::mutex> l(m);
    return x;
  }
};

// The capture geometry of capture_e2e: short, quick.
CaptureGoal capture_goal(double x0 = 50, double xf = 70) {
  CaptureGoal g;
  g.spec.profile = "erfinv";
  g.spec.x0 = x0;
  g.spec.xf = xf;
  g.spec.x_eps = (x0 + xf) / 2;
  g.spec.tau = 0.5;
  g.spec.gamma = 3;
  g.spec.entry_speed = 50;
  g.refine_psf = false;
  g.iterations = 30;
  return g;
}

// A planned move x0 -> xf at v_e 40 mm/s within the stage's limits, for ~execute.
ExecuteTrajectoryGoal execute_goal(double x0, double xf, const std::string& id) {
  CaptureRequest r;
  r.profile.name = "erfinv";
  r.profile.tau = 0.5;
  r.profile.gamma = 3;
  r.profile.entry_speed = 40;
  r.x0 = x0;
  r.xf = xf;
  r.x_eps = (x0 + xf) / 2;
  r.limits.travel_min = 0;
  r.limits.travel_max = 120;
  r.limits.v_max = 250;
  r.limits.a_max = 20000;
  ExecuteTrajectoryGoal g;
  g.trajectory = to_msg(plan_capture(r), 0.002, id);
  g.trajectory.header.frame_id = "stage_base";
  return g;
}

class Robustness : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    nh_ = new ros::NodeHandle;
    services_ = new test::PersistentServices;
    spinner_ = new ros::AsyncSpinner(2);
    spinner_->start();
    joints_ = new JointWatch;
    unhomed_joints_ = new JointWatch;
    subs_ = new std::vector<ros::Subscriber>{
        nh_->subscribe("joint_states", 10, &JointWatch::on, joints_),
        nh_->subscribe("unhomed/joint_states", 10, &JointWatch::on, unhomed_joints_)};
    capture_ = new CaptureClient("coordinator/capture", true);
    execute_ = new ExecuteClient("stage_driver/execute", true);
    ASSERT_TRUE(capture_->waitForServer(ros::Duration(90))) << "coordinator/capture is not up";
    ASSERT_TRUE(execute_->waitForServer(ros::Duration(30))) << "stage_driver/execute is not up";
    for (const char* s : {"planner/plan", "stage_driver/move_to", "stage_driver/stop",
                          "unhomed/stage_driver/move_to", "unhomed/stage_driver/assert_position"})
      ASSERT_TRUE(ros::service::waitForService(s, ros::Duration(30))) << s << " is not up";
  }
  static void TearDownTestSuite() {
    delete execute_;
    delete capture_;
    delete subs_;
    delete services_;
    spinner_->stop();
    delete spinner_;
    delete unhomed_joints_;
    delete joints_;
    delete nh_;
  }

  static MoveTo::Response move_to(double x, double speed = 0, const std::string& ns = "stage_driver") {
    MoveTo srv;
    srv.request.position = x;
    srv.request.speed = speed;
    EXPECT_TRUE(call(ns + "/move_to", srv)) << ns << "/move_to call failed";
    return srv.response;
  }
  static std_srvs::Trigger::Response trigger(const std::string& name) {
    std_srvs::Trigger srv;
    EXPECT_TRUE(call(name, srv)) << name << " call failed";
    return srv.response;
  }
  // A move_to running aside; the caller interrupts it.
  static std::future<MoveTo::Response> move_to_async(double x, double speed) {
    return std::async(std::launch::async, [x, speed] { return move_to(x, speed); });
  }
  static void at_rest_at(double x) {
    const MoveTo::Response r = move_to(x);
    ASSERT_TRUE(r.success) << r.message;
  }

  // Every service call goes through it: see persistent_services.hpp for why not ros::service::call.
  template <class Service>
  static bool call(const std::string& name, Service& srv) {
    return services_->call(name, srv);
  }

  static ros::NodeHandle* nh_;
  static test::PersistentServices* services_;
  static ros::AsyncSpinner* spinner_;
  static JointWatch *joints_, *unhomed_joints_;
  static std::vector<ros::Subscriber>* subs_;
  static CaptureClient* capture_;
  static ExecuteClient* execute_;
};
ros::NodeHandle* Robustness::nh_ = nullptr;
test::PersistentServices* Robustness::services_ = nullptr;
ros::AsyncSpinner* Robustness::spinner_ = nullptr;
JointWatch* Robustness::joints_ = nullptr;
JointWatch* Robustness::unhomed_joints_ = nullptr;
std::vector<ros::Subscriber>* Robustness::subs_ = nullptr;
CaptureClient* Robustness::capture_ = nullptr;
ExecuteClient* Robustness::execute_ = nullptr;

template <class Msg>
void publish_all(const std::string& topic, const std::vector<Msg>& msgs) {
  ros::NodeHandle nh;
  ros::Publisher pub = nh.advertise<Msg>(topic, 100);
  const auto t0 = SteadyClock::now();
  while (pub.getNumSubscribers() == 0 && seconds_since(t0) < 10) ros::WallDuration(0.05).sleep();
  EXPECT_GT(pub.getNumSubscribers(), 0u) << "nobody subscribes " << topic;
  for (const Msg& m : msgs) {
    pub.publish(m);
    ros::WallDuration(0.02).sleep();
  }
  ros::WallDuration(0.3).sleep();  // let the last ones be delivered before the publisher goes
}

sensor_msgs::Image image(uint32_t w, uint32_t h, const std::string& encoding, std::size_t bytes,
                         uint32_t step, ros::Time stamp = ros::Time(1, 0)) {
  sensor_msgs::Image m;
  m.header.stamp = stamp;
  m.width = w;
  m.height = h;
  m.encoding = encoding;
  m.step = step;
  m.data.assign(bytes, 7);
  return m;
}

TEST_F(Robustness, BadMessagesEverywhereLeaveTheManagerUpAndACaptureSucceeds) {
  const int pid = test::node_pid(kManager);
  ASSERT_GT(pid, 0) << "no " << kManager;

  // ---- topics: StageTrajectory (motion estimator: commanded; mock camera: ground_truth) ----
  std::vector<StageTrajectory> trajectories{test::issue_13_trajectory()};
  {
    StageTrajectory m = test::issue_13_trajectory();
    m.t = {0.0, kNaN};
    trajectories.push_back(m);
    m = test::issue_13_trajectory();
    m.x = {0.0};  // size mismatch
    trajectories.push_back(m);
    m = StageTrajectory();  // empty
    trajectories.push_back(m);
    m = test::issue_13_trajectory();
    m.t = {0.0, 10.0};
    m.x = {0.0, 1.0};
    m.exposure_end = 1.0;
    m.header.stamp = ros::Time(4294967290u, 0);  // + 10 s is past ros::Time's end
    trajectories.push_back(m);
    m.header.stamp = ros::Time(1, 0);
    m.t = {0.0, -1e12};  // decreasing, before time 0
    trajectories.push_back(m);
  }
  for (const char* topic : {"stage_driver/commanded", "stage_driver/ground_truth"})
    publish_all(topic, trajectories);

  // ---- ExposureEvent (motion estimator, mock camera, the echo) ----
  std::vector<ExposureEvent> exposures;
  {
    ExposureEvent e;
    e.trajectory_id = "g";
    e.start = ros::Time(10, 0);
    e.end = ros::Time(9, 0);  // ends before it starts
    exposures.push_back(e);
    e.end = ros::Time(4294967295u, 999999999);  // 136 years long
    e.start = ros::Time(0, 1);
    exposures.push_back(e);
    e.end = ros::Time(11, 0);
    e.start = ros::Time(10, 0);
    e.x_start = kNaN;
    exposures.push_back(e);
  }
  for (const char* topic : {"stage_driver/exposure", "camera/exposure"}) publish_all(topic, exposures);

  // ---- Image (motion estimator stream; coordinator and deblur camera/image_raw, latent) ----
  const std::vector<sensor_msgs::Image> images{
      image(0, 0, "mono8", 0, 0), image(320, 240, "mono8", 10, 320),   // data too short
      image(320, 240, "no_such_encoding", 320 * 240, 320), image(4000000000u, 1, "mono8", 0, 1),
      image(320, 240, "mono16", 320 * 240 * 2, 1),  // step below a row
      image(16, 16, "32FC1", 16 * 16 * 4, 64, ros::Time(4294967295u, 0))};
  // the estimator takes the tracking camera's stream (second_camera, the mock launch's mode)
  for (const char* topic : {"tracking_camera/image_raw", "camera/image_raw", "camera/latent"})
    publish_all(topic, images);

  // ---- PSF (coordinator, deblur: motion_estimator/psf) ----
  std::vector<PSF> psfs;
  {
    PSF p;
    p.header.stamp = ros::Time(1, 0);
    p.width = 3;
    p.height = 1;
    p.px_per_mm = 8;
    p.kernel = {0.5, 0.5};  // size mismatch
    psfs.push_back(p);
    p.kernel = {0.5, kNaN, 0.5};
    psfs.push_back(p);
    p.kernel = {0.5, 0.5, 0.5};  // sums to 1.5
    psfs.push_back(p);
    p.kernel = {0.25, 0.5, 0.25};
    p.px_per_mm = 0;
    psfs.push_back(p);
    p.px_per_mm = 8;
    p.source = 99;
    psfs.push_back(p);
    p.width = 4000000000u;  // the product overflows nothing, matches nothing
    psfs.push_back(p);
  }
  publish_all("motion_estimator/psf", psfs);
  // The deblur needs image and PSF with one stamp: a pair, both bad.
  publish_all("camera/image_raw", std::vector<sensor_msgs::Image>{image(0, 0, "mono8", 0, 0)});

  // ---- JointState (the coordinator's StageDriverClient) and the driver's heartbeat ----
  {
    sensor_msgs::JointState js;
    js.name = {"carriage", "carriage"};
    js.position = {kNaN};  // fewer positions than names
    sensor_msgs::JointState huge;
    huge.name = {"carriage"};
    huge.position = {1e300};
    publish_all("joint_states", std::vector<sensor_msgs::JointState>{js, huge});
    publish_all("stage_driver/heartbeat", std::vector<std_msgs::Empty>(5));
  }

  // ---- services ----
  {
    PlanCapture plan;
    plan.request.spec = capture_goal().spec;
    plan.request.spec.t0 = 1e300;  // the issue: refused with the raw "dual 32-bit range"
    ASSERT_TRUE(call("planner/plan", plan));
    EXPECT_FALSE(plan.response.success);
    EXPECT_NE(plan.response.message.find("t0 = 1e+300"), std::string::npos) << plan.response.message;
    EXPECT_NE(plan.response.message.find("1000000"), std::string::npos) << plan.response.message;
    std::printf("planner/plan t0 1e300: %s\n", plan.response.message.c_str());
    for (auto bad : std::vector<std::function<void(PlanCapture::Request&)>>{
             [](auto& r) { r.spec.tau = kNaN; },
             [](auto& r) { r.spec.entry_speed = 0; r.spec.delta = 1e300; },
             [](auto& r) { r.spec.profile = "no_such_profile"; },
             [](auto& r) { r.spec.rtd_table_y = {1, 2}; r.spec.profile = "table"; },
             [](auto& r) { r.override_limits = true; r.limits.v_max = kNaN; },
             [](auto& r) { r.angle_deg = kNaN; }}) {
      PlanCapture p;
      p.request.spec = capture_goal().spec;
      bad(p.request);
      ASSERT_TRUE(call("planner/plan", p));
      EXPECT_FALSE(p.response.success) << "accepted a bad request";
    }
  }
  for (const auto& [x, v] : std::vector<std::pair<double, double>>{
           {kNaN, 0}, {1e300, 0}, {10, -1}, {10, kNaN}, {-1e300, 0}, {10, 1e300}}) {
    const MoveTo::Response r = move_to(x, v);
    EXPECT_FALSE(r.success) << "move_to " << x << " at " << v << ": " << r.message;
  }
  {
    AssertPosition a;
    a.request.position = kNaN;
    ASSERT_TRUE(call("stage_driver/assert_position", a));
    EXPECT_FALSE(a.response.success);
    a.request.position = 1e300;
    ASSERT_TRUE(call("stage_driver/assert_position", a));
    EXPECT_FALSE(a.response.success) << a.response.message;
  }

  // ---- actions ----
  {
    ExecuteTrajectoryGoal g;
    g.trajectory = test::issue_13_trajectory();
    execute_->sendGoal(g);
    ASSERT_TRUE(execute_->waitForResult(ros::Duration(10)));
    EXPECT_EQ(execute_->getState(), State::REJECTED) << execute_->getState().getText();
    g.trajectory = execute_goal(0, 20, "nan").trajectory;
    g.trajectory.v[3] = kNaN;
    execute_->sendGoal(g);
    ASSERT_TRUE(execute_->waitForResult(ros::Duration(10)));
    EXPECT_EQ(execute_->getState(), State::REJECTED) << execute_->getState().getText();
  }
  for (auto bad : std::vector<std::function<void(CaptureGoal&)>>{
           [](auto& g) { g.iterations = 1000000; },  // the issue: accepted, ran > 100 s
           [](auto& g) { g.damping = kNaN; },
           [](auto& g) { g.boundary = "no_such_boundary"; },
           [](auto& g) { g.save_dir = "../escape"; },
           [](auto& g) { g.save_dir = "/etc"; }}) {
    CaptureGoal g = capture_goal();
    bad(g);
    capture_->sendGoal(g);
    ASSERT_TRUE(capture_->waitForResult(ros::Duration(10)));
    EXPECT_EQ(capture_->getState(), State::REJECTED) << capture_->getState().getText();
    std::printf("capture goal rejected: %s\n", capture_->getState().getText().c_str());
  }
  {
    CaptureGoal g = capture_goal();
    g.spec.t0 = 1e300;
    capture_->sendGoal(g);
    ASSERT_TRUE(capture_->waitForResult(ros::Duration(30)));
    EXPECT_NE(capture_->getState(), State::SUCCEEDED);
    EXPECT_NE(capture_->getResult()->report.message.find("t0"), std::string::npos)
        << capture_->getResult()->report.message;
  }

  // ---- the manager lives, and a normal capture works ----
  ros::WallDuration(1.0).sleep();
  EXPECT_EQ(test::node_pid(kManager), pid) << "the nodelet manager died (or restarted)";
  std::filesystem::remove_all(std::string(kSaveRoot) + "/after_bad_input");
  CaptureGoal g = capture_goal();
  g.refine_psf = true;
  g.save_dir = "after_bad_input";
  capture_->sendGoal(g);
  ASSERT_TRUE(capture_->waitForResult(ros::Duration(90)));
  const CaptureReport& report = capture_->getResult()->report;
  ASSERT_TRUE(report.success) << report.message;
  EXPECT_FALSE(report.saved_files.empty());
  for (const std::string& f : report.saved_files)
    EXPECT_EQ(f.rfind(kSaveRoot, 0), 0u) << f << " is outside the save root";
  EXPECT_EQ(test::node_pid(kManager), pid);
}

// ---- stop means stop ----

TEST_F(Robustness, StopInterruptsAMoveTo) {
  at_rest_at(0.0);
  // The issue: move_to 100 at 20 mm/s, ~stop 1.5 s later returned after 3.6 s "at rest at 100".
  const auto t0 = SteadyClock::now();
  auto move = move_to_async(100.0, 20.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const auto t_stop = SteadyClock::now();
  const std_srvs::Trigger::Response stop = trigger("stage_driver/stop");
  const double stop_s = seconds_since(t_stop);
  ASSERT_EQ(move.wait_for(std::chrono::seconds(30)), std::future_status::ready);
  const MoveTo::Response r = move.get();
  std::printf("~stop during move_to 100 mm at 20 mm/s, 1.5 s in: stop returned after %.3f s "
              "(\"%s\"), move_to after %.3f s at %.3f mm: %s\n",
              stop_s, stop.message.c_str(), seconds_since(t0), r.final_position, r.message.c_str());
  EXPECT_TRUE(stop.success) << stop.message;
  EXPECT_NE(stop.message.find("stopped at"), std::string::npos) << stop.message;
  EXPECT_FALSE(r.success) << "the move ran to its end: " << r.message;
  EXPECT_LT(r.final_position, 60.0) << "at 20 mm/s the carriage is ~30 mm out after 1.5 s";
  EXPECT_GT(r.final_position, 5.0);
}

TEST_F(Robustness, DisableStopsWaitsForRestAndDisables) {
  at_rest_at(0.0);
  auto move = move_to_async(100.0, 20.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  const auto t = SteadyClock::now();
  const std_srvs::Trigger::Response off = trigger("stage_driver/disable");
  const double disable_s = seconds_since(t);
  ASSERT_EQ(move.wait_for(std::chrono::seconds(30)), std::future_status::ready);
  const MoveTo::Response r = move.get();
  std::printf("~disable during move_to: returned after %.3f s (\"%s\"), carriage at %.3f mm\n",
              disable_s, off.message.c_str(), r.final_position);
  EXPECT_TRUE(off.success) << off.message;
  EXPECT_FALSE(r.success);
  EXPECT_LT(r.final_position, 60.0);
  const MoveTo::Response refused = move_to(0.0);
  EXPECT_FALSE(refused.success);
  EXPECT_NE(refused.message.find("disabled"), std::string::npos) << refused.message;
  EXPECT_TRUE(trigger("stage_driver/enable").success);
}

TEST_F(Robustness, AMoveTooSlowToEverEndIsRefusedNamingTheBound) {
  at_rest_at(0.0);
  auto slow = move_to_async(10.0, 1e-9);  // the issue: "busy" until ~stop
  if (slow.wait_for(std::chrono::seconds(10)) != std::future_status::ready) {
    trigger("stage_driver/stop");
    slow.wait();
    FAIL() << "move_to at 1e-9 mm/s was accepted and ran";
  }
  const MoveTo::Response r = slow.get();
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.message.find("max_move_duration"), std::string::npos) << r.message;
  std::printf("move_to 10 mm at 1e-9 mm/s: %s\n", r.message.c_str());
  EXPECT_TRUE(move_to(5.0).success) << "the driver must not stay busy";
}

TEST_F(Robustness, ActionCancelStopsACaptureMove) {
  at_rest_at(0.0);
  execute_->sendGoal(execute_goal(0.0, 100.0, "cancel_me"));
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  const auto t = SteadyClock::now();
  execute_->cancelGoal();
  ASSERT_TRUE(execute_->waitForResult(ros::Duration(30)));
  const double cancel_s = seconds_since(t);
  const auto result = execute_->getResult();
  std::printf("execute cancel 1 s into a 100 mm move: result after %.3f s at %.3f mm: %s\n",
              cancel_s, result->final_position, result->message.c_str());
  EXPECT_EQ(execute_->getState(), State::PREEMPTED) << execute_->getState().getText();
  EXPECT_LT(result->final_position, 90.0);
}

TEST_F(Robustness, CoordinatorCancelDuringPositioningStopsTheStage) {
  at_rest_at(100.0);
  std::mutex m;
  std::string phase;
  const auto t0 = SteadyClock::now();
  capture_->sendGoal(capture_goal(0.0, 20.0), CaptureClient::SimpleDoneCallback(),
                     CaptureClient::SimpleActiveCallback(),
                     [&](const CaptureFeedbackConstPtr& fb) {
                       std::lock_guard<std::mutex> l(m);
                       phase = fb->phase;
                     });
  for (;;) {
    {
      std::lock_guard<std::mutex> l(m);
      if (phase == "positioning") break;
    }
    ASSERT_LT(seconds_since(t0), 20.0) << "no positioning phase";
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(700));  // 100 mm back at 40 mm/s: 2.5 s
  const auto t = SteadyClock::now();
  capture_->cancelGoal();
  ASSERT_TRUE(capture_->waitForResult(ros::Duration(30)));
  const double cancel_s = seconds_since(t);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // a fresh joint state
  const double x = joints_->position();
  std::printf("coordinator cancel during positioning 100 -> 0 mm: result after %.3f s, carriage "
              "at %.3f mm: %s\n", cancel_s, x, capture_->getResult()->report.message.c_str());
  EXPECT_FALSE(capture_->getResult()->report.success);
  EXPECT_GT(x, 10.0) << "the positioning move ran to its end";
}

TEST_F(Robustness, CoordinatorCancelDuringDeblurringEndsRichardsonLucyEarly) {
  // The deblurring phase of an uncancelled capture at the most iterations, then a cancelled one.
  auto run = [&](bool cancel) {
    std::mutex m;
    std::string phase;
    SteadyClock::time_point t_deblur{};
    CaptureGoal g = capture_goal();
    g.iterations = 2000;
    capture_->sendGoal(g, CaptureClient::SimpleDoneCallback(), CaptureClient::SimpleActiveCallback(),
                       [&](const CaptureFeedbackConstPtr& fb) {
                         std::lock_guard<std::mutex> l(m);
                         if (fb->phase == "deblurring" && phase != "deblurring") t_deblur = SteadyClock::now();
                         phase = fb->phase;
                       });
    const auto t0 = SteadyClock::now();
    for (;;) {
      {
        std::lock_guard<std::mutex> l(m);
        if (phase == "deblurring") break;
      }
      if (seconds_since(t0) > 60 || capture_->getState().isDone()) return -1.0;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    SteadyClock::time_point t_cancel = SteadyClock::now();
    if (cancel) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      t_cancel = SteadyClock::now();
      capture_->cancelGoal();
    }
    EXPECT_TRUE(capture_->waitForResult(ros::Duration(120)));
    const double s = seconds_since(cancel ? t_cancel : t_deblur);
    EXPECT_EQ(capture_->getResult()->report.success, !cancel) << capture_->getResult()->report.message;
    return s;
  };
  const double full = run(false);
  const double after_cancel = run(true);
  std::printf("deblurring at 2000 RL iterations: %.3f s uncancelled; the cancelled capture's "
              "result %.3f s after the cancel\n", full, after_cancel);
  ASSERT_GT(full, 0.0);
  ASSERT_GT(after_cancel, 0.0);
  EXPECT_LT(after_cancel, 0.5 * full) << "RL ran on after the cancel";
  EXPECT_NE(capture_->getResult()->report.message.find("deblurring"), std::string::npos)
      << capture_->getResult()->report.message;
}

TEST_F(Robustness, CoordinatorCancelDuringTheComparisonKeepsTheRestoredImage) {
  // ~restored (the PSF used) goes out before the comparison, which a cancel still stops.
  std::mutex m;
  std::string phase;
  std::vector<ros::Time> restored;  // stamps of ~restored received
  ros::NodeHandle nh;
  ros::Subscriber sub = nh.subscribe<sensor_msgs::Image>(
      "coordinator/restored", 4, [&](const sensor_msgs::Image::ConstPtr& msg) {
        std::lock_guard<std::mutex> l(m);
        restored.push_back(msg->header.stamp);
      });
  ros::WallDuration(1.0).sleep();  // connected (a latched image of an earlier capture may come)
  CaptureGoal g = capture_goal();
  g.iterations = 2000;
  capture_->sendGoal(g, CaptureClient::SimpleDoneCallback(), CaptureClient::SimpleActiveCallback(),
                     [&](const CaptureFeedbackConstPtr& fb) {
                       std::lock_guard<std::mutex> l(m);
                       phase = fb->phase;
                     });
  const auto t0 = SteadyClock::now();
  for (;;) {
    {
      std::lock_guard<std::mutex> l(m);
      if (phase == "comparing") break;
    }
    ASSERT_LT(seconds_since(t0), 120.0) << "never reached the comparison (phase " << phase << ")";
    ASSERT_FALSE(capture_->getState().isDone()) << capture_->getResult()->report.message;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  capture_->cancelGoal();
  ASSERT_TRUE(capture_->waitForResult(ros::Duration(120)));
  const CaptureReport& r = capture_->getResult()->report;
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.message.find("comparing"), std::string::npos) << r.message;
  EXPECT_TRUE(std::isfinite(r.phase_ms.exposure_end_to_restored)) << "~restored was published";
  ros::WallDuration(0.5).sleep();
  std::lock_guard<std::mutex> l(m);
  EXPECT_NE(std::find(restored.begin(), restored.end(), r.exposure.start), restored.end())
      << "no ~restored for the cancelled capture";
}

// ---- safety beyond ROS ----

TEST_F(Robustness, AMoveWhoseClientStopsItsHeartbeatIsStopped) {
  at_rest_at(0.0);
  ros::Publisher beat = nh_->advertise<std_msgs::Empty>("stage_driver/heartbeat", 1);
  const auto t0 = SteadyClock::now();
  while (beat.getNumSubscribers() == 0 && seconds_since(t0) < 10) ros::WallDuration(0.02).sleep();
  execute_->sendGoal(execute_goal(0.0, 100.0, "heartbeat"));
  for (int i = 0; i < 5; ++i) {  // alive for 0.5 s, then "gone"
    beat.publish(std_msgs::Empty());
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const auto t_last = SteadyClock::now();
  ASSERT_TRUE(execute_->waitForResult(ros::Duration(30)));
  const auto result = execute_->getResult();
  std::printf("heartbeat stopped 0.5 s into a 100 mm move: result %.3f s after the last beat "
              "(heartbeat_timeout 1 s), at %.3f mm: %s\n",
              seconds_since(t_last), result->final_position, result->message.c_str());
  EXPECT_FALSE(result->success);
  EXPECT_NE(result->message.find("heartbeat"), std::string::npos) << result->message;
  EXPECT_LT(result->final_position, 100.0);
}

TEST_F(Robustness, AnUnhomedDriverRefusesMovesUntilThePositionIsAsserted) {
  const MoveTo::Response refused = move_to(5.0, 0, "unhomed/stage_driver");
  EXPECT_FALSE(refused.success);
  EXPECT_NE(refused.message.find("unknown"), std::string::npos) << refused.message;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_GT(unhomed_joints_->count, 0);
  EXPECT_TRUE(std::isnan(unhomed_joints_->position())) << "joint_states must say unknown (NaN)";
  AssertPosition a;
  a.request.position = 0.0;
  ASSERT_TRUE(call("unhomed/stage_driver/assert_position", a));
  EXPECT_TRUE(a.response.success) << a.response.message;
  const MoveTo::Response moved = move_to(5.0, 0, "unhomed/stage_driver");
  EXPECT_TRUE(moved.success) << moved.message;
  EXPECT_NEAR(moved.final_position, 5.0, 0.01);
}

TEST_F(Robustness, TheEStopStopsAMoveAndLatchesUntilReset) {
  const std::string ns = "unhomed/stage_driver";
  AssertPosition a;
  a.request.position = 0.0;
  ASSERT_TRUE(call(ns + "/assert_position", a));
  ASSERT_TRUE(a.response.success) << a.response.message;
  ros::Publisher button = nh_->advertise<std_msgs::Bool>(ns + "/mock/estop", 1, true);
  const auto t0 = SteadyClock::now();
  while (button.getNumSubscribers() == 0 && seconds_since(t0) < 10) ros::WallDuration(0.05).sleep();
  ASSERT_GT(button.getNumSubscribers(), 0u) << ns << "/mock/estop has no subscriber (estop/source mock)";
  const auto press = [&](bool on) {
    std_msgs::Bool m;
    m.data = on;
    button.publish(m);
  };
  auto move = std::async(std::launch::async, [&] { return move_to(100.0, 20.0, ns); });
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  const auto t_press = SteadyClock::now();
  press(true);
  ASSERT_EQ(move.wait_for(std::chrono::seconds(30)), std::future_status::ready);
  const MoveTo::Response r = move.get();
  std::printf("e-stop pressed 1 s into move_to 100 mm at 20 mm/s: move_to returned %.3f s later at "
              "%.3f mm: %s\n", seconds_since(t_press), r.final_position, r.message.c_str());
  EXPECT_FALSE(r.success) << "the move ran to its end: " << r.message;
  EXPECT_LT(r.final_position, 60.0);
  EXPECT_GT(r.final_position, 5.0);
  const MoveTo::Response refused = move_to(0.0, 0, ns);
  EXPECT_FALSE(refused.success);
  EXPECT_NE(refused.message.find("e-stop latched"), std::string::npos) << refused.message;
  const std_srvs::Trigger::Response held = trigger(ns + "/reset");
  EXPECT_FALSE(held.success) << "reset while the button is still pressed: " << held.message;
  press(false);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // > a few poll periods
  const std_srvs::Trigger::Response reset = trigger(ns + "/reset");
  EXPECT_TRUE(reset.success) << reset.message;
  const MoveTo::Response back = move_to(0.0, 0, ns);
  EXPECT_TRUE(back.success) << back.message;
}

}  // namespace
