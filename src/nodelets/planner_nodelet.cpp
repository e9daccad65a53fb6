// erfinv_stage/PlannerNodelet: the core capture planner as a ROS service, with the plan drawn in
// rviz on latched topics.
//
// Private (~) interface, see the README's nodelet table:
//   service ~plan        erfinv_stage/PlanCapture
//   latched ~path        nav_msgs/Path of the whole move (stage frame, metres)
//   latched ~markers     visualization_msgs/MarkerArray (ros/plan_markers.hpp)
//   latched ~trajectory  erfinv_stage/StageTrajectory (KIND_PLANNED)
//   latched ~psf         erfinv_stage/PSF (SOURCE_EXPECTED)
// Parameters: config/stage.yaml and config/planner.yaml, checked at start-up (a bad value stops
// the nodelet with NODELET_FATAL naming the key, value and bound); dynamic_reconfigure
// (cfg/Planner.cfg): profile, entry_speed, gamma, tau.
//
// How a request falls back to the configured defaults (the request is otherwise used as is):
//   spec.profile ""                        -> ~profile
//   spec.x0, spec.xf, spec.x_eps all 0     -> ~x0, ~xf, ~x_eps and ~t0 (the geometry as a group;
//                                             any of them non-zero: the request's four are used)
//   spec.tau 0, spec.gamma 0               -> ~tau, ~gamma
//   spec.entry_speed 0 and spec.delta 0    -> ~entry_speed and ~delta
//   override_limits false                  -> the stage limits (stage.yaml)
//   px_per_mm 0, sample_dt 0               -> ~px_per_mm, ~sample_dt
//   angle_deg 0                            -> ~angle_deg (send 360 for 0 deg when ~angle_deg != 0)
//   paper_timing, rtd_table_*              -> as given
// profile "optimal" without rtd_table_* is designed, and "recommend" chooses among the
// candidates (erfinv_stage/design/designed_capture.hpp, with the ~design_* settings): the
// response's message says what was chosen and why, and trajectory.spec is the chosen profile.
// A request that fails (InvalidArgument from the core, or bad limits) gets success = false and
// the exception's message, exactly what erfinv_plan prints; nothing is published.
#include "erfinv_stage/ros/conversions.hpp"
#include "erfinv_stage/core/profile_factory.hpp"
#include "erfinv_stage/design/designed_capture.hpp"
#include "erfinv_stage/ros/design_params.hpp"

#include <dynamic_reconfigure/server.h>
#include <erfinv_stage/PlannerConfig.h>
#include <nav_msgs/Path.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <mutex>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/ros/params.hpp"
#include "erfinv_stage/ros/plan_markers.hpp"

namespace erfinv_stage {

class PlannerNodelet : public nodelet::Nodelet {
 private:
  // The configured defaults a request falls back to.
  struct Defaults {
    CaptureSpec spec;
    double px_per_mm = 8.0;
    double angle_deg = 0.0;
    double sample_dt = 0.001;
  };

  // Everything a successful request produces, published together.
  struct Outputs {
    StageTrajectory trajectory;
    PSF psf;
    nav_msgs::Path path;
    visualization_msgs::MarkerArray markers;
    std::string design;  // what a designed profile (optimal, recommend) chose, and why
  };

  static std::vector<std::string> accepted_profiles() {
    std::vector<std::string> names = profile_names();
    names.push_back("recommend");
    return names;
  }

  void onInit() override {
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    try {
      load_parameters(pnh);
      // The defaults must plan within the stage limits, or the configuration is wrong.
      PlanCapture::Request req;
      Outputs first = plan(req);
      advertise(pnh);
      if (publish_on_start_) publish(first);
      NODELET_INFO_STREAM("planner ready: default " << first.trajectory.spec.profile << ", t_f "
                          << first.trajectory.t_final << " s, " << first.trajectory.t.size()
                          << " samples" << (first.design.empty() ? "" : "; " + first.design));
    } catch (const std::exception& e) {
      NODELET_FATAL_STREAM("planner cannot start: " << e.what());
      throw;  // the nodelet loader reports the failed load; a planner_node exits with 1
    }
  }

  void load_parameters(const ros::NodeHandle& pnh) {
    stage_ = load_stage_config(pnh);
    Defaults d;
    const PlannerConfig lo = PlannerConfig::__getMin__(), hi = PlannerConfig::__getMax__();
    d.spec.profile = params::get_one_of(pnh, "profile", "erfinv", accepted_profiles());
    d.spec.x0 = params::get_double(pnh, "x0", 0.0);
    d.spec.xf = params::get_double(pnh, "xf", 120.0);
    d.spec.x_eps = params::get_double(pnh, "x_eps", 60.0);
    d.spec.t0 = params::get_non_negative(pnh, "t0", 0.0);
    // The same ranges as cfg/Planner.cfg, so dynamic_reconfigure never clamps a YAML value silently.
    d.spec.tau = params::get_in_range(pnh, "tau", 0.5, lo.tau, hi.tau);
    d.spec.gamma = params::get_in_range(pnh, "gamma", 3.0, lo.gamma, hi.gamma);
    d.spec.entry_speed =
        params::get_in_range(pnh, "entry_speed", 50.0, lo.entry_speed, hi.entry_speed);
    d.spec.delta = params::get_non_negative(pnh, "delta", 0.0);
    d.spec.paper_timing = params::get_bool(pnh, "paper_timing", false);
    d.px_per_mm = params::get_positive(pnh, "px_per_mm", 8.0);
    d.angle_deg = params::get_in_range(pnh, "angle_deg", 0.0, -360.0, 360.0);
    d.sample_dt = params::get_in_range(pnh, "sample_dt", 0.001, 1e-5, 0.1);
    publish_on_start_ = params::get_bool(pnh, "publish_on_start", true);
    design_ = load_design_settings(pnh);
    style_.frame_id = stage_.frames.stage_base;
    style_.bar_height = params::get_in_range(pnh, "marker_bar_height", style_.bar_height, 1e-4, 10.0);
    style_.line_width = params::get_in_range(pnh, "marker_line_width", style_.line_width, 1e-5, 1.0);
    style_.window_width =
        params::get_in_range(pnh, "marker_window_width", style_.window_width, 1e-5, 1.0);
    std::lock_guard<std::mutex> lock(mutex_);
    defaults_ = d;
  }

  void advertise(ros::NodeHandle& pnh) {
    path_pub_ = pnh.advertise<nav_msgs::Path>("path", 1, true);
    markers_pub_ = pnh.advertise<visualization_msgs::MarkerArray>("markers", 1, true);
    trajectory_pub_ = pnh.advertise<StageTrajectory>("trajectory", 1, true);
    psf_pub_ = pnh.advertise<PSF>("psf", 1, true);
    // The server reads ~profile, ~entry_speed, ~gamma, ~tau, already checked above.
    reconfigure_ = std::make_unique<dynamic_reconfigure::Server<PlannerConfig>>(reconfigure_mutex_, pnh);
    reconfigure_->setCallback(
        [this](PlannerConfig& config, uint32_t) { on_reconfigure(config); });
    service_ = pnh.advertiseService("plan", &PlannerNodelet::on_plan, this);
  }

  void on_reconfigure(PlannerConfig& config) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::vector<std::string> names = accepted_profiles();
    if (std::find(names.begin(), names.end(), config.profile) == names.end()) {
      NODELET_ERROR_STREAM("dynamic_reconfigure: profile '" << config.profile
                           << "' is not a profile; keeping '" << defaults_.spec.profile << "'");
      config.profile = defaults_.spec.profile;
    }
    defaults_.spec.profile = config.profile;
    defaults_.spec.entry_speed = config.entry_speed;
    defaults_.spec.gamma = config.gamma;
    defaults_.spec.tau = config.tau;
  }

  // The request with the configured defaults filled in (rule at the top of this file and in
  // CaptureSpec.msg); `used` lists each default taken, for the response's message.
  CaptureSpec resolve(const CaptureSpec& in, Defaults* d_out, std::string* used) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const Defaults& d = defaults_;
    *d_out = d;
    CaptureSpec s = in;
    const auto note = [used](const std::string& what) { *used += (used->empty() ? "" : ", ") + what; };
    if (s.profile.empty()) note("profile " + (s.profile = d.spec.profile));
    if (s.x0 == 0.0 && s.xf == 0.0 && s.x_eps == 0.0) {
      s.x0 = d.spec.x0;
      s.xf = d.spec.xf;
      s.x_eps = d.spec.x_eps;
      s.t0 = d.spec.t0;
      note("geometry x0 " + number(s.x0) + ", xf " + number(s.xf) + ", x_eps " + number(s.x_eps) + " mm");
    }
    if (s.tau == 0.0) note("tau " + number(s.tau = d.spec.tau) + " s");
    if (s.gamma == 0.0) note("gamma " + number(s.gamma = d.spec.gamma) + " mm");
    if (s.entry_speed == 0.0 && s.delta == 0.0) {
      s.entry_speed = d.spec.entry_speed;
      s.delta = d.spec.delta;
      note("entry_speed " + number(s.entry_speed) + " mm/s");
    }
    return s;
  }

  // Plans a request; throws InvalidArgument (the core's message) when it cannot be planned.
  Outputs plan(const PlanCapture::Request& req, std::string* defaults_used = nullptr) {
    Defaults d;
    std::string used;
    const CaptureSpec spec = resolve(req.spec, &d, &used);
    if (defaults_used) *defaults_used = used;
    const StageLimits limits = req.override_limits ? from_msg(req.limits) : stage_.limits;
    const double px_per_mm = req.px_per_mm == 0.0 ? d.px_per_mm : req.px_per_mm;
    const double angle_deg = req.angle_deg == 0.0 ? d.angle_deg : req.angle_deg;
    const double sample_dt = req.sample_dt == 0.0 ? d.sample_dt : req.sample_dt;
    require_positive("px_per_mm", px_per_mm);
    require_finite("angle_deg", angle_deg);
    require_positive("sample_dt", sample_dt);

    CaptureRequest request = to_request(spec, limits);
    Outputs out;
    if (is_designed_profile(request.profile)) {
      DesignSettings design = design_;
      design.px_per_mm = px_per_mm;
      const DesignedCapture designed = design_capture(request, design);
      request = designed.request;
      out.design = designed.summary;
    }
    const CapturePlan plan = plan_capture(request);
    const std::string id = "plan-" + std::to_string(++count_) + "-" + spec.profile;

    out.trajectory = to_msg(plan, sample_dt, id);
    out.trajectory.header.frame_id = stage_.frames.stage_base;
    out.psf = to_msg(psf_from_profile(*plan.profile, px_per_mm, angle_deg, PsfSource::Expected));
    out.psf.header.frame_id = stage_.frames.camera;
    out.psf.trajectory_id = id;
    // Stamp 0: a plan has no execution time yet; rviz then draws it with the latest tf.
    out.path = to_path(out.trajectory.t, out.trajectory.x, stage_.frames.stage_base, ros::Time(0));
    // One bar per pixel of the 1-D (0 degree) PSF: the stage's own axis.
    const Psf psf_1d = angle_deg == 0.0 ? from_msg(out.psf)
                                        : psf_from_profile(*plan.profile, px_per_mm, 0.0);
    out.markers = plan_markers(plan, psf_1d, style_);
    return out;
  }

  bool on_plan(PlanCapture::Request& req, PlanCapture::Response& res) {
    try {
      std::string used;
      Outputs out = plan(req, &used);
      res.trajectory = out.trajectory;
      res.psf = out.psf;
      res.success = true;
      res.message = "planned " + out.trajectory.trajectory_id +
                    (out.design.empty() ? "" : ": " + out.design) +
                    (used.empty() ? "" : " (defaults: " + used + ")");
      publish(out);
    } catch (const std::exception& e) {  // InvalidArgument; anything else is reported the same
      res.success = false;
      res.message = e.what();
      NODELET_WARN_STREAM("plan refused: " << e.what());
    }
    return true;  // the call itself succeeded; success says whether the plan did
  }

  void publish(const Outputs& out) {
    path_pub_.publish(out.path);
    markers_pub_.publish(out.markers);
    trajectory_pub_.publish(out.trajectory);
    psf_pub_.publish(out.psf);
  }

  StageConfig stage_;
  PlanMarkerStyle style_;
  DesignSettings design_;  // read-only after onInit
  bool publish_on_start_ = true;
  mutable std::mutex mutex_;  // defaults_
  Defaults defaults_;
  std::atomic<unsigned long> count_{0};

  ros::Publisher path_pub_, markers_pub_, trajectory_pub_, psf_pub_;
  ros::ServiceServer service_;
  boost::recursive_mutex reconfigure_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<PlannerConfig>> reconfigure_;
};

}  // namespace erfinv_stage

PLUGINLIB_EXPORT_CLASS(erfinv_stage::PlannerNodelet, nodelet::Nodelet)
