// erfinv_stage/MotionEstimatorNodelet: measures the stage's actual motion from the short-exposure
// frame stream with ViSP and publishes the refined PSF of each exposure.
//
// Inputs (public handle, remappable):
//   stream/image_raw          sensor_msgs/Image (image_transport), each frame stamped at its time
//                             (the launch remaps it to tracking_camera/image_raw for a second camera)
//   stage_driver/commanded    StageTrajectory: the plan, header.stamp = ROS time of t = 0
//   stage_driver/exposure     ExposureEvent: the exposure's start/end
//   camera/exposure           ExposureEvent echo (optional): the camera has sent all its frames
//   stage_driver/psf          PSF SOURCE_EXECUTED: the baseline a fit must beat (F-test)
//   stage_driver/exposed_executed  StageTrajectory KIND_EXECUTED up to just past the exposure,
//                             sent mid-move, and
//   stage_driver/executed     the whole move's: the first that comes is the model the fit
//                             measures deviations from (without either, the plan)
// Outputs (private ~, latched):
//   ~measured       StageTrajectory KIND_MEASURED over the exposure window (stamp = commanded's)
//   ~measured_path  nav_msgs/Path of it (stage_base, metres)
//   ~psf            PSF: SOURCE_MEASURED when the F-test supports the fit over the executed motion;
//                   else the executed PSF (the expected one without it) with fallback = true and
//                   the reason (consistent with executed motion, too few frames, ...); unobservable
//                   names the parameters held at the executed value
//   /diagnostics    residual RMS, latency, scale, position jumps, frames tracked / lost
// Per exposure: frames with stamps on the commanded move are tracked as they arrive; the
// estimate runs as soon as the exposure, the executed PSF, a model covering the stream window
// (exposure end + ~stream_margin) and the camera's echo (or a frame past the window) are in,
// mid-move; without those early messages once the move has ended and the stream has gone quiet
// for ~settle_time after passing the exposure end (or the echo came), or has been quiet for
// ~max_wait (motion/move_observation.hpp). The tracked pixels become mm at the stream camera's geometry
// (~stream_mode second_camera: the tracking camera's, ~tracking_camera/*; pulse_train: the
// capture camera's), the PSFs are drawn at the capture camera's (~px_per_mm, ~motion_angle_deg).
// Parameters: config/motion_estimator.yaml (+ config/tracking_camera.yaml), the README's nodelet
// table (ros/motion_estimator_params.hpp; a bad value stops the nodelet naming key, value, bound).
#include "erfinv_stage/core/heap_retention.hpp"
#include "erfinv_stage/ros/conversions.hpp"

#include <cv_bridge/cv_bridge.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <image_transport/image_transport.h>
#include <nav_msgs/Path.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>

#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/motion/move_observation.hpp"
#include "erfinv_stage/ros/guarded.hpp"
#include "erfinv_stage/ros/motion_estimate_diagnostics.hpp"
#include "erfinv_stage/ros/motion_estimator_params.hpp"
#include "erfinv_stage/ros/ros_time.hpp"

namespace erfinv_stage {

class MotionEstimatorNodelet : public nodelet::Nodelet {
 private:
  // The move being observed, with its commanded message.
  struct Capture {
    StageTrajectory commanded;
    MoveObservation observation;
    ExposureEvent exposure;  // once observation.has_exposure()
  };

 public:
  void onInit() override {
    retain_freed_heap_memory();  // process-wide: the manager's image buffers are reused
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    int queue = 0;
    try {
      const MotionEstimatorParams p = load_motion_estimator_params(pnh);
      o_ = p.observation;
      frame_id_ = p.frame_id;
      queue = p.frame_queue_size;
    } catch (const std::exception& e) {
      NODELET_FATAL_STREAM("motion estimator: " << e.what());
      throw;
    }
    measured_pub_ = pnh.advertise<StageTrajectory>("measured", 2, true);
    path_pub_ = pnh.advertise<nav_msgs::Path>("measured_path", 2, true);
    psf_pub_ = pnh.advertise<PSF>("psf", 4, true);
    it_ = std::make_unique<image_transport::ImageTransport>(nh);
    // Every callback is guarded: a bad message is logged and dropped, never the manager.
    image_sub_ = it_->subscribe("stream/image_raw", queue, guarded_callback<sensor_msgs::Image>(
        "motion estimator: stream/image_raw", [this](const auto& m) { on_frame(m); }));
    commanded_sub_ = nh.subscribe<StageTrajectory>("stage_driver/commanded", 4, guarded_callback<StageTrajectory>(
        "motion estimator: stage_driver/commanded", [this](const auto& m) { on_commanded(m); }));
    exposure_sub_ = nh.subscribe<ExposureEvent>("stage_driver/exposure", 4, guarded_callback<ExposureEvent>(
        "motion estimator: stage_driver/exposure", [this](const auto& m) { on_exposure(m); }));
    echo_sub_ = nh.subscribe<ExposureEvent>("camera/exposure", 4, guarded_callback<ExposureEvent>(
        "motion estimator: camera/exposure", [this](const auto& m) {
          for_capture(m->trajectory_id, "exposure echo", [&](MoveObservation& o) { o.camera_done(wall_now()); });
        }));
    executed_psf_sub_ = nh.subscribe<PSF>("stage_driver/psf", 4, guarded_callback<PSF>(
        "motion estimator: stage_driver/psf", [this](const auto& m) {
          for_capture(m->trajectory_id, "executed PSF", [&](MoveObservation& o) { o.set_executed_psf(from_msg(*m)); });
        }));
    // The motion played up to just past the exposure (mid-move) and the whole move's: the
    // first that comes is the fit's model.
    for (const bool played_so_far : {true, false}) {
      const std::string topic = played_so_far ? "stage_driver/exposed_executed" : "stage_driver/executed";
      executed_subs_.push_back(nh.subscribe<StageTrajectory>(topic, 4, guarded_callback<StageTrajectory>(
          "motion estimator: " + topic, [this, played_so_far](const auto& m) { on_executed(m, played_so_far); })));
    }
    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    updater_->setHardwareID("motion estimator (" + to_string(o_.tracker.method) + ")");
    updater_->add("motion estimator", this, &MotionEstimatorNodelet::diagnose);
    diag_timer_ = nh.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) { updater_->update(); });
    poll_timer_ = nh.createTimer(ros::Duration(0.05), [this](const ros::TimerEvent& e) {
      guarded("motion estimator: poll", [&] { poll(e); });
    });
    const StreamGeometry& g = o_.geometry;
    NODELET_INFO_STREAM("motion estimator: " << to_string(o_.tracker.method) << " tracking frames at "
                        << g.tracking.px_per_mm << " px/mm, " << g.tracking.angle_deg
                        << " deg; PSF at " << g.capture.px_per_mm << " px/mm, " << g.capture.angle_deg << " deg");
  }

 private:
  static double wall_now() { return ros::WallTime::now().toSec(); }
  // Plan time of a ROS time, for the move being observed.
  double plan_time(const ros::Time& t) const { return seconds_between(t, capture_->commanded.header.stamp); }

  void on_commanded(const StageTrajectory::ConstPtr& msg) {
    validate_trajectory_msg(*msg);  // a bad one is dropped (guarded) before it replaces the move
    std::lock_guard<std::mutex> lock(mutex_);
    if (capture_) finish_locked("a new move was commanded before the stream ended");
    CommandedMove move;
    move.x_eps = msg->spec.x_eps;
    move.t_final = msg->t.empty() ? 0.0 : msg->t.back();
    try {
      move.plan = plan_from_msg(*msg);
    } catch (const std::exception& e) {
      move.plan_error = e.what();
      NODELET_ERROR_STREAM("motion estimator: cannot rebuild the plan of '" << msg->trajectory_id
                           << "': " << e.what());
    }
    capture_.reset(new Capture{*msg, MoveObservation(std::move(move), o_, wall_now()), {}});
  }

  void on_exposure(const ExposureEvent::ConstPtr& msg) {
    validate_exposure_msg(*msg);
    std::lock_guard<std::mutex> lock(mutex_);
    if (!capture_ || msg->trajectory_id != capture_->commanded.trajectory_id) {
      NODELET_WARN_STREAM("motion estimator: exposure of '" << msg->trajectory_id
                          << "' does not belong to the commanded move; ignored");
      return;
    }
    capture_->observation.set_exposure(plan_time(msg->start), plan_time(msg->end), msg->frame_starts.size());
    capture_->exposure = *msg;
  }

  void on_executed(const StageTrajectory::ConstPtr& m, bool played_so_far) {
    for_capture(m->trajectory_id, "executed motion", [&](MoveObservation& o) {
      std::vector<TrajectoryState> samples = samples_from_msg(*m);
      const double offset = plan_time(m->header.stamp);  // 0: the driver stamps both at t = 0
      for (TrajectoryState& p : samples) p.t += offset;
      if (o.set_executed_motion(std::move(samples), played_so_far))
        NODELET_DEBUG_STREAM("motion estimator: '" << m->trajectory_id << "': model "
                             << (played_so_far ? "exposed_executed" : "executed"));
    });
  }

  // A message (`what`) about the current capture, given to its observation; others are ignored.
  template <class F>
  void for_capture(const std::string& id, const char* what, F&& give) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!capture_ || id != capture_->commanded.trajectory_id) return;
    try {
      give(capture_->observation);
    } catch (const std::exception& e) {
      NODELET_WARN_STREAM("motion estimator: " << what << " of '" << id << "' unusable: " << e.what());
    }
  }

  void on_frame(const sensor_msgs::ImageConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!capture_) return;
    const double t = plan_time(msg->header.stamp);
    cv::Mat image;  // stays empty when unreadable: tracked as a lost frame, so the estimate says so
    try {
      image = cv_bridge::toCvShare(msg)->image;  // the tracker converts any depth to 8-bit grey
    } catch (const std::exception& e) {
      NODELET_WARN_STREAM_THROTTLE(5.0, "motion estimator: frame at " << t << " s: " << e.what());
    }
    if (!capture_->observation.add_frame(t, image, wall_now())) return;
    const FrameTranslation& f = capture_->observation.frames().back().translation;
    NODELET_DEBUG_STREAM("motion estimator: frame t " << t << " s: " << (f.ok ? "" : "LOST ")
                         << f.dx << ", " << f.dy << " px, score " << f.score << " " << f.reason);
  }

  void poll(const ros::TimerEvent&) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!capture_) return;
    const MoveObservation::Due due =
        capture_->observation.due(plan_time(ros::Time::now()), wall_now());
    if (!due.now) return;
    if (due.early) ++early_;  // all was in, mid-move or not
    finish_locked(due.problem);
  }

  // Estimates, publishes and forgets the current capture.
  void finish_locked(const std::string& problem) {
    const std::unique_ptr<Capture> c = std::move(capture_);
    const std::string& id = c->commanded.trajectory_id;
    const MoveResult r = c->observation.finish(problem);
    if (!r.has_exposure) {
      NODELET_WARN_STREAM("motion estimator: '" << id << "': " << problem << "; nothing to refine");
      ++skipped_;
      return;
    }
    const MotionEstimate& est = r.estimate;
    last_ = est;
    ++estimates_;
    if (!est.ok()) ++fallbacks_;

    const ros::Time t0 = c->commanded.header.stamp;
    if (est.fitted && !est.t.empty()) {
      StageTrajectory m = to_measured_msg(c->commanded, est, r.window);
      if (m.header.frame_id.empty()) m.header.frame_id = frame_id_;
      measured_pub_.publish(m);
      try {
        path_pub_.publish(to_path(m.t, m.x, frame_id_, t0));
      } catch (const std::exception& e) {
        NODELET_WARN_STREAM("motion estimator: no measured path: " << e.what());
      }
    }
    if (!r.psf) {
      NODELET_ERROR_STREAM("motion estimator: '" << id << "': " << est.reason << "; no PSF published");
      return;
    }
    PSF out = to_msg(r.psf->psf);
    out.header.stamp = c->exposure.start;
    out.header.frame_id = c->exposure.header.frame_id;
    out.trajectory_id = c->exposure.trajectory_id;
    out.fallback = r.psf->fallback;
    out.fallback_reason = r.psf->reason;
    out.unobservable = r.psf->unobservable;
    psf_pub_.publish(out);
    if (r.psf->fallback) {
      std::ostringstream fit;
      if (est.fitted)
        fit << "; fit: latency " << est.fit.latency * 1e3 << " ms, scale " << est.fit.scale << ", "
            << est.fit.jumps.size() << " jumps";
      NODELET_WARN_STREAM("motion estimator: '" << id << "': " << to_string(r.psf->psf.source) << " PSF: "
                          << r.psf->reason << " (" << est.frames << " frames, " << est.frames_lost
                          << " lost, " << est.frames_in_window << " in the exposure, "
                          << est.reinitialisations << " template renewals" << fit.str() << ")");
    } else {
      NODELET_INFO_STREAM("motion estimator: '" << id << "': latency " << est.fit.latency * 1e3
                          << " ms, scale " << est.fit.scale << ", " << est.fit.jumps.size()
                          << " jumps, residual RMS " << est.fit.residual_rms * 1e3 << " um over "
                          << est.fit.samples_used << " frames (" << est.frames_lost << " lost)");
    }
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& st) {
    std::lock_guard<std::mutex> lock(mutex_);
    st.add("method", to_string(o_.tracker.method));
    st.add("estimates", estimates_);
    st.add("fallbacks", fallbacks_);
    st.add("estimates by the early rule (all in mid-move)", early_);
    st.add("moves without exposure", skipped_);
    if (capture_) {
      st.add("tracking", capture_->commanded.trajectory_id);
      st.add("frames so far", capture_->observation.frames().size());
    }
    if (!last_) {
      st.summary(diagnostic_msgs::DiagnosticStatus::OK, "waiting for a capture");
      return;
    }
    add_motion_estimate_diagnostics(st, *last_);
  }

  MoveObservationOptions o_;
  std::string frame_id_ = "stage_base";
  std::mutex mutex_;
  std::unique_ptr<Capture> capture_;
  std::optional<MotionEstimate> last_;
  int estimates_ = 0, fallbacks_ = 0, skipped_ = 0, early_ = 0;

  std::unique_ptr<image_transport::ImageTransport> it_;
  image_transport::Subscriber image_sub_;
  ros::Subscriber commanded_sub_, exposure_sub_, echo_sub_, executed_psf_sub_;
  std::vector<ros::Subscriber> executed_subs_;
  ros::Publisher measured_pub_, path_pub_, psf_pub_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::Timer diag_timer_, poll_timer_;
};

}  // namespace erfinv_stage

PLUGINLIB_EXPORT_CLASS(erfinv_stage::MotionEstimatorNodelet, nodelet::Nodelet)
