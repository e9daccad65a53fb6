// rostest of erfinv_stage/PlannerNodelet (test/planner.test): the service against the core
// planner, the latched topics against the plan, bad requests, start-up validation and
// dynamic_reconfigure.
#include "erfinv_stage/ros/conversions.hpp"
#include "erfinv_stage/core/profile_factory.hpp"

#include <erfinv_stage/PlannerConfig.h>
#include <gtest/gtest.h>
#include <nav_msgs/Path.h>
#include <nodelet/NodeletLoad.h>
#include <nodelet/NodeletUnload.h>
#include <ros/ros.h>
#include <visualization_msgs/MarkerArray.h>

#include <cmath>
#include <functional>
#include <iostream>
#include <limits>
#include <mutex>
#include <optional>

#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "erfinv_stage/ros/params.hpp"
#include "reconfigure_client.hpp"

namespace erfinv_stage {
namespace {

constexpr double kWait = 10.0;  // s, for latched messages and services on a loaded VM

// The latest message and the number received on each latched topic.
struct Topics {
  std::mutex m;
  nav_msgs::Path path;
  visualization_msgs::MarkerArray markers;
  StageTrajectory trajectory;
  PSF psf;
  int n_path = 0, n_markers = 0, n_trajectory = 0, n_psf = 0;
};

class PlannerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    nh_ = new ros::NodeHandle;
    topics_ = new Topics;
    Topics* t = topics_;
    subs_.push_back(nh_->subscribe<nav_msgs::Path>("/planner/path", 10, [t](const nav_msgs::PathConstPtr& m) {
      std::lock_guard<std::mutex> l(t->m); t->path = *m; ++t->n_path; }));
    subs_.push_back(nh_->subscribe<visualization_msgs::MarkerArray>(
        "/planner/markers", 10, [t](const visualization_msgs::MarkerArrayConstPtr& m) {
          std::lock_guard<std::mutex> l(t->m); t->markers = *m; ++t->n_markers; }));
    subs_.push_back(nh_->subscribe<StageTrajectory>("/planner/trajectory", 10, [t](const StageTrajectoryConstPtr& m) {
      std::lock_guard<std::mutex> l(t->m); t->trajectory = *m; ++t->n_trajectory; }));
    subs_.push_back(nh_->subscribe<PSF>("/planner/psf", 10, [t](const PSFConstPtr& m) {
      std::lock_guard<std::mutex> l(t->m); t->psf = *m; ++t->n_psf; }));
    ASSERT_TRUE(ros::service::waitForService("/planner/plan", ros::Duration(30)));
    client_ = new ros::ServiceClient(nh_->serviceClient<PlanCapture>("/planner/plan"));
  }

  // Wait (wall clock) until pred() holds under the topics' lock.
  static bool wait_for(const std::function<bool(Topics&)>& pred, double seconds = kWait) {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
    while (ros::WallTime::now() < end) {
      {
        std::lock_guard<std::mutex> l(topics_->m);
        if (pred(*topics_)) return true;
      }
      ros::WallDuration(0.02).sleep();
    }
    return false;
  }

  static PlanCapture::Response call(const PlanCapture::Request& req) {
    PlanCapture srv;
    srv.request = req;
    EXPECT_TRUE(client_->call(srv)) << "the service call itself failed";
    return srv.response;
  }

  // A request with every field given (no fallback to the planner's defaults).
  static PlanCapture::Request full_request(const std::string& profile) {
    PlanCapture::Request r;
    r.spec.profile = profile;
    r.spec.x0 = 0;
    r.spec.xf = 120;
    r.spec.x_eps = 60;
    r.spec.t0 = 0;
    r.spec.tau = 0.5;
    r.spec.gamma = 3;
    r.spec.entry_speed = 50;
    if (profile == "table" || profile == "optimal") {  // optimal with samples: as designed
      r.spec.rtd_table_y = {-3, -1.5, 0, 1.5, 3};
      r.spec.rtd_table_value = {1, 2, 3, 2, 1};
    }
    r.px_per_mm = 8;
    r.angle_deg = 0;
    r.sample_dt = 0.002;
    return r;
  }

  static StageLimits stage_limits() { return load_stage_limits(ros::NodeHandle("/planner")); }

  static ros::NodeHandle* nh_;
  static Topics* topics_;
  static std::vector<ros::Subscriber> subs_;
  static ros::ServiceClient* client_;
};

ros::NodeHandle* PlannerTest::nh_ = nullptr;
Topics* PlannerTest::topics_ = nullptr;
std::vector<ros::Subscriber> PlannerTest::subs_;
ros::ServiceClient* PlannerTest::client_ = nullptr;

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return std::numeric_limits<double>::infinity();
  double d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

const visualization_msgs::Marker* find_marker(const visualization_msgs::MarkerArray& a,
                                              const std::string& ns, int id = 0) {
  for (const auto& m : a.markers)
    if (m.ns == ns && m.id == id && m.action == visualization_msgs::Marker::ADD) return &m;
  return nullptr;
}

int count_ns(const visualization_msgs::MarkerArray& a, const std::string& ns) {
  int n = 0;
  for (const auto& m : a.markers) n += (m.ns == ns && m.action == visualization_msgs::Marker::ADD);
  return n;
}

// ---- the service returns what the core returns, for every profile; topics agree ----
TEST_F(PlannerTest, EveryProfileMatchesTheCoreAndTheTopicsAgree) {
  const StageLimits limits = stage_limits();
  int planned = 0;
  for (const std::string& name : profile_names()) {
    SCOPED_TRACE("profile " + name);
    const PlanCapture::Request req = full_request(name);
    const PlanCapture::Response res = call(req);

    CapturePlan core;
    try {
      core = plan_capture(to_request(req.spec, limits));
    } catch (const InvalidArgument& e) {
      EXPECT_FALSE(res.success);
      EXPECT_EQ(res.message, e.what());
      continue;
    }
    ASSERT_TRUE(res.success) << res.message;
    ++planned;
    const StageTrajectory expected = to_msg(core, req.sample_dt, res.trajectory.trajectory_id);
    const StageTrajectory& got = res.trajectory;
    EXPECT_EQ(got.kind, StageTrajectory::KIND_PLANNED);
    EXPECT_EQ(got.header.frame_id, "stage_base");
    EXPECT_EQ(got.spec.profile, name);
    ASSERT_EQ(got.t.size(), expected.t.size());
    EXPECT_LE(max_abs_diff(got.t, expected.t), 1e-12);
    EXPECT_LE(max_abs_diff(got.x, expected.x), 1e-9);
    EXPECT_LE(max_abs_diff(got.v, expected.v), 1e-9);
    EXPECT_LE(max_abs_diff(got.a, expected.a), 1e-6);
    EXPECT_NEAR(got.t[1] - got.t[0], req.sample_dt, 1e-12);
    EXPECT_DOUBLE_EQ(got.exposure_start, core.exposure_start);
    EXPECT_DOUBLE_EQ(got.exposure_end, core.exposure_end);
    EXPECT_DOUBLE_EQ(got.exposure_start_x, 57.0);
    EXPECT_DOUBLE_EQ(got.exposure_end_x, 63.0);
    EXPECT_DOUBLE_EQ(got.t_center, core.t_center);
    EXPECT_DOUBLE_EQ(got.t_final, core.t_final);
    EXPECT_DOUBLE_EQ(got.delta, core.profile->delta());
    EXPECT_DOUBLE_EQ(got.amplitude, core.profile->amplitude());
    EXPECT_DOUBLE_EQ(got.control_effort, core.control_effort);
    EXPECT_DOUBLE_EQ(got.peak_speed, core.peak_speed);
    EXPECT_DOUBLE_EQ(got.limits.v_max, limits.v_max);
    EXPECT_DOUBLE_EQ(got.limits.a_max, limits.a_max);
    EXPECT_DOUBLE_EQ(got.limits.travel_max, limits.travel_max);
    // The message rebuilds the same request (what the stage driver does).
    const CaptureRequest back = to_request(got);
    EXPECT_EQ(back.profile.name, name);
    EXPECT_DOUBLE_EQ(back.x_eps, 60.0);
    EXPECT_DOUBLE_EQ(back.limits.a_max, limits.a_max);

    // The expected PSF, exactly the core's.
    const Psf psf = psf_from_profile(*core.profile, 8.0, 0.0);
    EXPECT_EQ(res.psf.source, PSF::SOURCE_EXPECTED);
    EXPECT_EQ(res.psf.trajectory_id, got.trajectory_id);
    ASSERT_EQ(res.psf.width, static_cast<uint32_t>(psf.kernel.cols));
    ASSERT_EQ(res.psf.height, static_cast<uint32_t>(psf.kernel.rows));
    ASSERT_EQ(res.psf.kernel.size(), psf.kernel.total());
    double sum = 0;
    for (std::size_t i = 0; i < res.psf.kernel.size(); ++i) {
      EXPECT_FLOAT_EQ(res.psf.kernel[i], psf.kernel.at<float>(static_cast<int>(i)));
      sum += res.psf.kernel[i];
    }
    EXPECT_NEAR(sum, 1.0, 1e-4);
    EXPECT_NO_THROW(from_msg(res.psf));

    // The latched topics carry this plan.
    const std::string id = got.trajectory_id;
    const std::size_t n = got.t.size();
    ASSERT_TRUE(wait_for([&](Topics& t) {
      const auto* label = find_marker(t.markers, "label");
      return t.trajectory.trajectory_id == id && t.psf.trajectory_id == id &&
             t.path.poses.size() == n && label && label->text.rfind(name + " ", 0) == 0;
    })) << "the latched topics did not show plan " << id;
    std::lock_guard<std::mutex> l(topics_->m);
    const nav_msgs::Path& path = topics_->path;
    EXPECT_EQ(path.header.frame_id, "stage_base");
    EXPECT_NEAR(path.poses.front().pose.position.x, got.x.front() * 1e-3, 1e-12);
    EXPECT_NEAR(path.poses.back().pose.position.x, got.x.back() * 1e-3, 1e-12);
    EXPECT_NEAR(path.poses.front().pose.position.x, 0.0, 1e-9);    // x0 = 0 mm
    EXPECT_NEAR(path.poses.back().pose.position.x, 0.120, 1e-9);   // xf = 120 mm
    EXPECT_NEAR((path.poses.back().header.stamp - path.poses.front().header.stamp).toSec(),
                got.t.back() - got.t.front(), 1e-6);
    const auto& markers = topics_->markers;
    ASSERT_FALSE(markers.markers.empty());
    EXPECT_EQ(markers.markers.front().action, visualization_msgs::Marker::DELETEALL);
    const auto* window = find_marker(markers, "exposure");
    ASSERT_NE(window, nullptr);
    ASSERT_EQ(window->points.size(), 2u);
    EXPECT_NEAR(window->points[0].x, 0.057, 1e-12);
    EXPECT_NEAR(window->points[1].x, 0.063, 1e-12);
    EXPECT_FLOAT_EQ(window->color.r, 1.0f);
    EXPECT_FLOAT_EQ(window->color.g, 0.0f);
    EXPECT_FLOAT_EQ(window->color.b, 1.0f);
    EXPECT_EQ(count_ns(markers, "rtd"), static_cast<int>(psf.kernel.total()));
    // The tallest bar stands on the peak PSF pixel.
    double k_max = 0;
    cv::Point at;
    cv::minMaxLoc(psf.kernel, nullptr, &k_max, nullptr, &at);
    const auto* tallest = find_marker(markers, "rtd", at.x);
    ASSERT_NE(tallest, nullptr);
    for (const auto& m : markers.markers)
      if (m.ns == "rtd") { EXPECT_LE(m.scale.z, tallest->scale.z * (1 + 1e-9)); }
    const auto* speed = find_marker(markers, "speed");
    ASSERT_NE(speed, nullptr);
    EXPECT_EQ(speed->points.size(), speed->colors.size());
    EXPECT_NEAR(speed->points.front().x, 0.0, 1e-9);
    EXPECT_NEAR(speed->points.back().x, 0.120, 1e-9);
    const auto* points = find_marker(markers, "points");
    ASSERT_NE(points, nullptr);
    ASSERT_EQ(points->points.size(), 3u);
    EXPECT_NEAR(points->points[0].x, 0.057, 1e-12);
    EXPECT_NEAR(points->points[1].x, 0.060, 1e-12);
    EXPECT_NEAR(points->points[2].x, 0.063, 1e-12);
  }
  std::cout << "planned " << planned << " of " << profile_names().size() << " profiles\n";
  EXPECT_GE(planned, 3) << "most profiles should plan at Table I with v_e = 50 mm/s";
}

// ---- profile: recommend and profile: optimal (no samples) are designed, and say so ----
TEST_F(PlannerTest, DesignedProfilesSayWhatTheyChoseWithinTheLimits) {
  PlanCapture::Request req = full_request("recommend");
  req.override_limits = true;
  req.limits.a_max = 300;
  req.limits.v_max = 250;
  PlanCapture::Response res = call(req);
  ASSERT_TRUE(res.success) << res.message;
  EXPECT_NE(res.message.find(": recommend chose "), std::string::npos) << res.message;
  EXPECT_NE(res.message.find("predicted MSE"), std::string::npos) << res.message;
  const StageTrajectory& got = res.trajectory;
  EXPECT_NE(got.spec.profile, "recommend");
  EXPECT_NE(res.message.find("chose " + got.spec.profile), std::string::npos) << res.message;
  EXPECT_LE(got.peak_accel, 300 * (1 + 1e-9));
  // The message alone rebuilds the chosen plan (what the stage driver does).
  const CapturePlan rebuilt = plan_capture(to_request(got));
  EXPECT_DOUBLE_EQ(rebuilt.t_final, got.t_final);
  EXPECT_DOUBLE_EQ(got.limits.a_max, 300);

  req = full_request("optimal");
  req.spec.rtd_table_y.clear();
  req.spec.rtd_table_value.clear();
  req.spec.entry_speed = 20;
  req.override_limits = true;
  req.limits.a_max = 300;
  res = call(req);
  ASSERT_TRUE(res.success) << res.message;
  EXPECT_NE(res.message.find("optimal at 20 mm/s"), std::string::npos) << res.message;
  EXPECT_EQ(res.trajectory.spec.profile, "optimal");
  EXPECT_FALSE(res.trajectory.spec.rtd_table_y.empty());
  EXPECT_LE(res.trajectory.peak_accel, 300 * (1 + 1e-9));
  EXPECT_DOUBLE_EQ(plan_capture(to_request(res.trajectory)).t_final, res.trajectory.t_final);

  // Infeasible: the usual error, naming the limit and the nearest feasible value.
  req.spec.entry_speed = 50;
  res = call(req);
  EXPECT_FALSE(res.success);
  EXPECT_NE(res.message.find("a_max = 300"), std::string::npos) << res.message;
  EXPECT_NE(res.message.find("largest feasible entry_speed"), std::string::npos) << res.message;
  // v_min travels in the limits message: dwell stops at x_eps.
  req = full_request("dwell");
  req.override_limits = true;
  req.limits.v_min = 5;
  res = call(req);
  EXPECT_FALSE(res.success);
  EXPECT_NE(res.message.find("v_min = 5"), std::string::npos) << res.message;
}

// ---- fields left 0 / empty take the configured defaults (config/planner.yaml) ----
TEST_F(PlannerTest, EmptyRequestTakesTheConfiguredDefaults) {
  const PlanCapture::Response res = call(PlanCapture::Request());
  ASSERT_TRUE(res.success) << res.message;
  ros::NodeHandle p("/planner");
  std::string profile;
  double x_eps = 0, tau = 0, gamma = 0, v_e = 0, dt = 0, ppm = 0;
  ASSERT_TRUE(p.getParam("profile", profile));
  ASSERT_TRUE(p.getParam("x_eps", x_eps) && p.getParam("tau", tau) && p.getParam("gamma", gamma) &&
              p.getParam("entry_speed", v_e) && p.getParam("sample_dt", dt) &&
              p.getParam("px_per_mm", ppm));
  EXPECT_EQ(res.trajectory.spec.profile, profile);
  EXPECT_DOUBLE_EQ(res.trajectory.spec.x_eps, x_eps);
  EXPECT_DOUBLE_EQ(res.trajectory.spec.tau, tau);
  EXPECT_DOUBLE_EQ(res.trajectory.spec.gamma, gamma);
  EXPECT_DOUBLE_EQ(res.trajectory.spec.entry_speed, v_e);
  EXPECT_NEAR(res.trajectory.t[1] - res.trajectory.t[0], dt, 1e-12);
  EXPECT_DOUBLE_EQ(res.psf.px_per_mm, ppm);
  // Table I erfinv at v_e = 50 mm/s (docs/MATH.md §14): delta = 1.528256 mm.
  if (profile == "erfinv") { EXPECT_NEAR(res.trajectory.delta, 1.528256, 1e-5); }
}

// ---- bad requests: success = false with the core's message; nothing is published ----
TEST_F(PlannerTest, BadRequestsFailCleanlyAndChangeNothing) {
  const PlanCapture::Response good = call(full_request("erfinv"));
  ASSERT_TRUE(good.success) << good.message;
  const std::string id = good.trajectory.trajectory_id;
  ASSERT_TRUE(wait_for([&](Topics& t) { return t.trajectory.trajectory_id == id && t.psf.trajectory_id == id; }));
  ros::WallDuration(0.5).sleep();  // let the path and markers of this plan arrive too
  int n_path, n_markers, n_trajectory, n_psf;
  {
    std::lock_guard<std::mutex> l(topics_->m);
    n_path = topics_->n_path; n_markers = topics_->n_markers;
    n_trajectory = topics_->n_trajectory; n_psf = topics_->n_psf;
  }

  const StageLimits limits = stage_limits();
  struct Bad {
    std::string what;
    PlanCapture::Request req;
    std::string expected;  // empty: take the core's message for the same spec
  };
  std::vector<Bad> bad;
  auto add = [&](const std::string& what, const std::function<void(PlanCapture::Request&)>& f,
                 const std::string& expected = "") {
    Bad b{what, full_request("erfinv"), expected};
    f(b.req);
    bad.push_back(b);
  };
  add("erfinv below 2 gamma / tau", [](PlanCapture::Request& r) { r.spec.entry_speed = 5; });
  add("negative tau", [](PlanCapture::Request& r) { r.spec.tau = -1; });
  add("NaN x0", [](PlanCapture::Request& r) { r.spec.x0 = std::nan(""); });
  add("xf beyond the travel", [](PlanCapture::Request& r) { r.spec.xf = 500; });
  add("window outside the move", [](PlanCapture::Request& r) { r.spec.x_eps = 119; });
  add("unknown profile", [](PlanCapture::Request& r) { r.spec.profile = "nope"; });
  add("a_max override too low", [](PlanCapture::Request& r) {
    r.override_limits = true;
    r.limits.travel_min = 0;
    r.limits.travel_max = 0;  // no travel limit
    r.limits.a_max = 100;
  });
  add("inverted travel override", [](PlanCapture::Request& r) {
    r.override_limits = true;
    r.limits.travel_min = 10;
    r.limits.travel_max = 5;
  }, "limits.travel_min = 10 is invalid: must be < limits.travel_max = 5 (both 0: no travel limit)");
  add("negative px_per_mm", [](PlanCapture::Request& r) { r.px_per_mm = -1; },
      "px_per_mm = -1 is invalid: must be > 0");
  add("negative sample_dt", [](PlanCapture::Request& r) { r.sample_dt = -0.1; },
      "sample_dt = -0.1 is invalid: must be > 0");

  for (const Bad& b : bad) {
    SCOPED_TRACE(b.what);
    std::string expected = b.expected;
    if (expected.empty()) {
      const StageLimits l = b.req.override_limits ? from_msg(b.req.limits) : limits;
      try {
        plan_capture(to_request(b.req.spec, l));
        ADD_FAILURE() << "the core plans this request";
      } catch (const InvalidArgument& e) {
        expected = e.what();
      }
    }
    const PlanCapture::Response res = call(b.req);
    EXPECT_FALSE(res.success);
    EXPECT_EQ(res.message, expected);
    EXPECT_TRUE(res.trajectory.t.empty());
    EXPECT_TRUE(res.psf.kernel.empty());
  }

  ros::WallDuration(1.0).sleep();  // anything published would have arrived by now
  std::lock_guard<std::mutex> l(topics_->m);
  EXPECT_EQ(topics_->n_path, n_path);
  EXPECT_EQ(topics_->n_markers, n_markers);
  EXPECT_EQ(topics_->n_trajectory, n_trajectory);
  EXPECT_EQ(topics_->n_psf, n_psf);
  EXPECT_EQ(topics_->trajectory.trajectory_id, id);
  EXPECT_EQ(topics_->psf.trajectory_id, id);
}

// ---- a bad parameter stops the nodelet at start-up, naming the parameter, value and bound ----
TEST_F(PlannerTest, BadParametersAreReportedAndStopTheNodelet) {
  ros::NodeHandle bad("/planner_bad");
  bad.setParam("v_max", -3.0);
  try {
    load_stage_limits(bad);
    ADD_FAILURE() << "v_max = -3 was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()), "/planner_bad/v_max = -3 is invalid: must be >= 0");
  }
  bad.setParam("v_max", std::string("fast"));
  try {
    load_stage_limits(bad);
    ADD_FAILURE() << "v_max = 'fast' was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()), "/planner_bad/v_max = 'fast' (a string) is invalid: must be a number");
  }
  bad.setParam("v_max", 100.0);
  bad.setParam("profile", std::string("zigzag"));
  try {
    params::get_one_of(bad, "profile", "erfinv", profile_names());
    ADD_FAILURE() << "profile zigzag was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("/planner_bad/profile = 'zigzag' is invalid: must be one of ", 0), 0u)
        << e.what();
  }
  // A missing parameter takes its default, checked, and is written back to the server.
  EXPECT_DOUBLE_EQ(params::get_positive(bad, "px_per_mm", 8.0), 8.0);
  double written = 0;
  EXPECT_TRUE(bad.getParam("px_per_mm", written));
  EXPECT_DOUBLE_EQ(written, 8.0);

  // The nodelet itself refuses to start with such a value.
  ASSERT_TRUE(ros::service::waitForService("/erfinv_manager/load_nodelet", ros::Duration(10)));
  bad.setParam("profile", std::string("erfinv"));
  bad.setParam("gamma", 500.0);  // beyond dynamic_reconfigure's range [0.01, 60]
  nodelet::NodeletLoad load;
  load.request.name = "/planner_bad";
  load.request.type = "erfinv_stage/PlannerNodelet";
  // The manager answers a failed load with a failed call (its callback returns success).
  const bool loaded = ros::service::call("/erfinv_manager/load_nodelet", load) && load.response.success;
  EXPECT_FALSE(loaded) << "the planner started with gamma = 500";
  if (loaded) {
    nodelet::NodeletUnload unload;
    unload.request.name = "/planner_bad";
    ros::service::call("/erfinv_manager/unload_nodelet", unload);
  }
  // The manager and the good planner are still there.
  EXPECT_TRUE(call(full_request("erfinv")).success);
}

// ---- dynamic_reconfigure changes the defaults a request falls back to ----
TEST_F(PlannerTest, DynamicReconfigureChangesTheDefaults) {
  const ReconfigureClient<PlannerConfig> client("/planner");
  const std::optional<PlannerConfig> current = client.current(ros::Duration(10));
  ASSERT_TRUE(current);
  PlannerConfig config = *current;
  const PlannerConfig original = config;
  config.profile = "linear";
  config.tau = 0.25;
  ASSERT_TRUE(client.set(config));
  PlanCapture::Response res = call(PlanCapture::Request());
  ASSERT_TRUE(res.success) << res.message;
  EXPECT_EQ(res.trajectory.spec.profile, "linear");
  EXPECT_DOUBLE_EQ(res.trajectory.spec.tau, 0.25);
  EXPECT_NEAR(res.trajectory.exposure_end - res.trajectory.exposure_start, 0.25, 1e-9);

  // A profile name that does not exist is refused and the old one kept.
  config.profile = "zigzag";
  ASSERT_TRUE(client.set(config));
  res = call(PlanCapture::Request());
  ASSERT_TRUE(res.success) << res.message;
  EXPECT_EQ(res.trajectory.spec.profile, "linear");

  ASSERT_TRUE(client.set(original));
  res = call(PlanCapture::Request());
  EXPECT_EQ(res.trajectory.spec.profile, original.profile);
}

}  // namespace
}  // namespace erfinv_stage
