// erfinv_stage/CaptureCoordinatorNodelet: one action goal = plan -> execute -> image ->
// refine PSF -> deblur -> report.
//
//   action  ~capture                 erfinv_stage/Capture (goals while one runs are rejected)
//   uses    planner/plan             erfinv_stage/PlanCapture
//           stage_driver/move_to     erfinv_stage/MoveTo: a positioning move to the plan's x0 first
//                                    when the carriage is not there (feedback phase "positioning")
//           stage_driver/execute     erfinv_stage/ExecuteTrajectory (cancel -> stage to rest)
//           joint_states             where the carriage is (joint ~joint_name)
//           camera/image_raw         the long exposure (stamp: exposure start)
//           camera/latent            the sharp view (mock camera only; optional: without it the
//                                    report's MSE/PSNR are NaN and its message says so)
//           camera/status            diagnostic_msgs/DiagnosticStatus (optional; the Aravis camera):
//                                    ERROR before the move fails the capture before anything moves;
//                                    ERROR during it (camera lost) fails it with that reason
//           motion_estimator/psf     the refined PSF (when the goal asks for refinement): measured
//                                    when its F-test beats the executed motion, else the executed
// The baseline is the stage driver's executed PSF (in its execute result); the planned one is
// restored too, for comparison. The report says which PSF was used (psf_used) and why.
//   publishes ~restored, ~restored_expected (32FC1, the exposure's header), ~report (latched)
//
// Every wait has a timeout (parameters: config/coordinator.yaml, the README's nodelet table); a
// capture that times out or is cancelled stops the stage and fails with the reason. The
// restoration is deconvolution/restore.hpp's, through experiment/capture_evaluation.hpp.
// A move the driver aborted for lateness (an edge later than its abort_lateness_us) is planned
// afresh, positioned and tried again up to ~lateness_retries times; the report counts the
// attempts and gives each retry's figures.
#include "erfinv_stage/ros/conversions.hpp"

#include <diagnostic_msgs/DiagnosticStatus.h>
#include <image_transport/image_transport.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/image_encodings.h>

#include <chrono>
#include <mutex>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/experiment/capture_evaluation.hpp"
#include "erfinv_stage/experiment/capture_progress.hpp"
#include "erfinv_stage/experiment/save_dir.hpp"
#include "erfinv_stage/ros/capture_action.hpp"
#include "erfinv_stage/ros/image_conversions.hpp"
#include "erfinv_stage/ros/inbox.hpp"
#include "erfinv_stage/ros/params.hpp"
#include "erfinv_stage/ros/ros_time.hpp"
#include "erfinv_stage/ros/single_goal_server.hpp"
#include "erfinv_stage/ros/stage_driver_client.hpp"

namespace erfinv_stage {

namespace {

// A capture that cannot go on; the message is the report's reason.
struct CaptureFailed : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace

class CaptureCoordinatorNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    try {
      plan_timeout_ = params::get_positive(pnh, "plan_timeout", 5.0);
      move_timeout_margin_ = params::get_positive(pnh, "move_timeout_margin", 10.0);
      image_timeout_ = params::get_positive(pnh, "image_timeout", 10.0);
      psf_timeout_ = params::get_positive(pnh, "psf_timeout", 10.0);
      stamp_tolerance_ = params::get_positive(pnh, "stamp_tolerance", 0.005);
      restore_defaults_ = load_restore_options(pnh);
      positioning_speed_ = params::get_non_negative(pnh, "positioning_speed", 0.0);
      positioning_timeout_ = params::get_positive(pnh, "positioning_timeout", 30.0);
      position_tolerance_ = params::get_positive(pnh, "position_tolerance", 0.001);
      joint_name_ = params::get_string(pnh, "joint_name", "carriage");
      lateness_retries_ = params::get_int_in_range(pnh, "lateness_retries", 1, 0, 3);
      save_root_ = params::get_string(pnh, "save_root", default_save_root());
    } catch (const InvalidArgument& e) {
      NODELET_FATAL_STREAM("coordinator cannot start: " << e.what());
      throw;
    }

    image_transport::ImageTransport it(nh);
    image_sub_ = it.subscribe("camera/image_raw", 2, [this](const sensor_msgs::ImageConstPtr& m) {
      images_.push(m);
    });
    latent_sub_ = it.subscribe("camera/latent", 2, [this](const sensor_msgs::ImageConstPtr& m) {
      latents_.push(m);
    });
    camera_status_sub_ = nh.subscribe<diagnostic_msgs::DiagnosticStatus>(
        "camera/status", 4, [this](const diagnostic_msgs::DiagnosticStatus::ConstPtr& m) {
          std::lock_guard<std::mutex> lock(camera_mutex_);
          camera_error_ = m->level >= diagnostic_msgs::DiagnosticStatus::ERROR;
          if (camera_error_) {
            camera_error_since_ = std::chrono::steady_clock::now();
            camera_error_message_ = m->message;
          }
        });
    psf_sub_ = nh.subscribe<PSF>("motion_estimator/psf", 4,
                                 [this](const PSF::ConstPtr& m) { psfs_.push(m); });
    plan_client_ = nh.serviceClient<PlanCapture>("planner/plan");
    stage_ = std::make_unique<StageDriverClient>(nh, joint_name_);

    image_transport::ImageTransport pit(pnh);
    restored_pub_ = pit.advertise("restored", 1, true);
    restored_expected_pub_ = pit.advertise("restored_expected", 1, true);
    report_pub_ = pnh.advertise<CaptureReport>("report", 1, true);

    // A bad goal is rejected before it runs (bounds of restore.hpp, save_dir within save_root).
    server_.set_validator([this](const CaptureGoal& goal) {
      return capture_goal_problem(goal, restore_defaults_, save_root_);
    });
    server_.start(
        pnh, "capture", [this](const CaptureGoal& goal, CaptureResult& result, std::string& text) {
          return run(goal, result, text);
        },
        [](const std::string& why) {
          CaptureResult result;
          result.report = empty_report();
          result.report.message = why;
          return result;
        },
        "rejected: a capture is already running (one at a time)");
    NODELET_INFO("capture coordinator ready: action %s/capture, save_root %s",
                 pnh.getNamespace().c_str(), save_root_.c_str());
  }

  bool stopping() const { return server_.stopping(); }

  void feedback(const CaptureProgress& progress) {
    CaptureFeedback fb;
    fb.phase = to_string(progress.phase);
    fb.progress = progress.fraction;
    server_.publish_feedback(fb);
  }
  void feedback(CapturePhase phase) { feedback(capture_progress(phase)); }

  bool run(const CaptureGoal& goal, CaptureResult& result, std::string& text) {
    CaptureReport& report = result.report = empty_report();
    try {
      capture(goal, report);
      report.success = true;
    } catch (const std::exception& e) {
      report.success = false;
      report.message = e.what();
      stage_->stop();
    }
    report_pub_.publish(report);
    if (report.success)
      NODELET_INFO_STREAM("capture " << report.trajectory_id << ": " << report.message);
    else
      NODELET_ERROR_STREAM("capture failed: " << report.message);
    text = report.message;
    return report.success;
  }

  void check_cancel(const std::string& phase) const {
    if (server_.cancel_requested()) throw CaptureFailed("cancelled by the client during " + phase);
    if (stopping()) throw CaptureFailed("shutting down during " + phase);
  }

  // Runs one stage step; its failure becomes the capture's, prefixed with the phase.
  template <class Step>
  auto stage_step(const std::string& phase, Step step) {
    try {
      return step();
    } catch (const std::runtime_error& e) {
      throw CaptureFailed(phase + ": " + e.what());
    }
  }

  void capture(const CaptureGoal& goal, CaptureReport& report) {
    const auto stop = [this] { return stopping(); };
    RestoreOptions restore = restore_options(goal, restore_defaults_);  // nothing moves for a bad goal
    restore.cancelled = [this] { return stopping(); };  // polled between RL iterations
    // ---- planning, positioning, moving and exposing. A move the driver aborted for lateness
    // is planned afresh (a trajectory id of its own: the camera and the motion estimator key
    // their work by it) and tried again, up to lateness_retries times. ----
    PlanCapture plan;
    ExecuteTrajectoryResultConstPtr moved;
    std::chrono::steady_clock::time_point move_begin;
    for (report.attempts = 1;; ++report.attempts) {
      feedback(CapturePhase::Planning);
      if (!plan_client_.waitForExistence(ros::Duration(plan_timeout_)))
        throw CaptureFailed("planning: service " + plan_client_.getService() +
                            " not available within " + number(plan_timeout_) + " s");
      plan = PlanCapture();
      plan.request.spec = goal.spec;
      if (!plan_client_.call(plan))
        throw CaptureFailed("planning: the call to " + plan_client_.getService() + " failed");
      if (!plan.response.success) throw CaptureFailed("planning: " + plan.response.message);
      const StageTrajectory& traj = plan.response.trajectory;
      record_plan(traj, report);
      check_cancel("planning");

      // the driver runs a plan only from where the carriage is
      if (!stage_->is_at(traj.x.front(), position_tolerance_)) {
        feedback(CapturePhase::Positioning);
        stage_step("positioning to x0", [&] {
          return stage_->move_to(traj.x.front(), positioning_speed_, plan_timeout_,
                                 positioning_timeout_, stop);
        });
      }
      check_cancel("positioning");

      feedback(CapturePhase::Moving);
      {
        std::lock_guard<std::mutex> lock(camera_mutex_);
        if (camera_error_) throw CaptureFailed("camera not ready (nothing moved): " + camera_error_message_);
      }
      move_begin = std::chrono::steady_clock::now();
      images_.clear();
      latents_.clear();
      psfs_.clear();
      try {
        moved = stage_->execute(
            traj, plan_timeout_, move_timeout_margin_,
            // by value: a late feedback must not reach this frame after it has returned.
            // Exposing: the driver's plan time lies in the exposure window; progress: edges played.
            [this, start = traj.exposure_start, end = traj.exposure_end](
                const ExecuteTrajectoryFeedbackConstPtr& fb) {
              feedback(move_progress(fb->progress, fb->t >= start && fb->t <= end));
            },
            stop);
        break;
      } catch (const MoveFailed& e) {
        report.timing = e.result->timing;
        if (!e.result->timing.aborted_late) throw CaptureFailed("moving: " + std::string(e.what()));
        const std::string why = "aborted for lateness (" + lateness_figures(e.result->timing) +
                                "): " + e.what();
        if (static_cast<int>(report.attempts) > lateness_retries_)
          throw CaptureFailed("moving: attempt " + std::to_string(report.attempts) + " of " +
                              std::to_string(lateness_retries_ + 1) + " " + why);
        report.retries.push_back("attempt " + std::to_string(report.attempts) + " " + why);
        NODELET_WARN_STREAM("capture " << traj.trajectory_id << ": RETRY: attempt " << report.attempts
                                       << " " << why << "; trying again (lateness_retries "
                                       << lateness_retries_ << ")");
      } catch (const std::runtime_error& e) {
        throw CaptureFailed("moving: " + std::string(e.what()));
      }
    }
    check_cancel("moving");
    const StageTrajectory& traj = plan.response.trajectory;
    report.timing = moved->timing;
    report.exposure = moved->exposure;

    // ---- image ----
    feedback(CapturePhase::Exposing);
    const ros::Time start = moved->exposure.start;
    // A camera/status ERROR since the move began (the camera lost) ends the wait with its reason.
    const auto camera_lost = [this, move_begin]() -> std::string {
      std::lock_guard<std::mutex> lock(camera_mutex_);
      return camera_error_since_ >= move_begin ? camera_error_message_ : std::string();
    };
    const auto image = images_.wait_for(
        [&](const sensor_msgs::Image& m) {
          return std::abs(seconds_between(m.header.stamp, start)) <= stamp_tolerance_;
        },
        image_timeout_, [&] { return stopping() || !camera_lost().empty(); });
    check_cancel("exposing");
    if (!image && !camera_lost().empty())
      throw CaptureFailed("image: the camera was lost during the capture: " + camera_lost());
    if (!image)
      throw CaptureFailed("image: no exposure on camera/image_raw stamped at the exposure start " +
                          number(start.toSec()) + " s within " + number(image_timeout_) +
                          " s of the move's end");
    const cv::Mat blurred = image_to_float_mono(*image);
    // The mock camera's latent view comes with the exposure; a real camera has none.
    const auto latent_msg = latents_.wait_for(
        [&](const sensor_msgs::Image& m) {
          return seconds_between(m.header.stamp, start) >= -stamp_tolerance_ &&
                 seconds_between(m.header.stamp, moved->exposure.end) <= stamp_tolerance_;
        },
        0.5, stop);
    cv::Mat latent;
    if (latent_msg) latent = image_to_float_mono(*latent_msg);
    if (!latent.empty() && latent.size() != blurred.size()) latent.release();

    // ---- estimating: the executed PSF is the baseline; a measured one must beat it ----
    feedback(CapturePhase::Estimating);
    report.psf_l1_executed_vs_planned = moved->psf_l1_executed_vs_planned;
    report.psf_l1_exceeded = moved->psf_l1_exceeded;
    std::vector<NamedPsf> psfs{{"expected", from_msg(plan.response.psf).kernel}};
    if (!moved->psf.kernel.empty()) psfs.push_back({"executed", from_msg(moved->psf).kernel});
    report.psf_used = psfs.back().source;
    report.psf_used_reason = moved->psf.kernel.empty() ? "the stage driver sent no executed PSF"
                                                       : "refinement not asked for";
    report.psf_sources.push_back("expected");
    if (psfs.size() > 1) report.psf_sources.push_back("executed");
    if (goal.refine_psf) {
      const auto psf = psfs_.wait_for(
          [&](const PSF& m) { return m.trajectory_id == traj.trajectory_id; }, psf_timeout_, stop);
      check_cancel("estimating");
      if (!psf)
        throw CaptureFailed("estimating: no PSF on motion_estimator/psf for trajectory " +
                            traj.trajectory_id + " within " + number(psf_timeout_) + " s");
      report.psf_used_reason = psf->fallback_reason;
      report.unobservable = psf->unobservable;
      if (!psf->fallback && psf_source_from_msg(psf->source) == PsfSource::Measured) {
        psfs.push_back({"measured", from_msg(*psf).kernel});
        report.psf_used = "measured";
        report.psf_sources.push_back("measured");
      } else {
        report.psf_sources.push_back("fallback: " + psf->fallback_reason);
      }
    }

    // ---- deblurring ----
    feedback(CapturePhase::Deblurring);
    const CaptureEvaluation eval = evaluate_capture(blurred, latent, psfs, restore);
    check_cancel("deblurring");
    record_evaluation(eval, report);
    publish_restored(restored_expected_pub_, image->header, eval.restorations.front().image);
    publish_restored(restored_pub_, image->header, eval.restorations.back().image);

    if (!goal.save_dir.empty())
      report.saved_files = save_capture_images(confine_save_dir(save_root_, goal.save_dir).string(),
                                               blurred, latent, eval);
    feedback(CapturePhase::Done);
    report.message = "captured " + report.profile + " in " + number(report.t_final) +
                     " s; restored with " + eval.restorations.back().psf_source + " PSF (" +
                     report.psf_used_reason + ")";
    if (latent.empty())
      report.message += "; no latent view (a real camera): MSE and PSNR are NaN";
    if (report.attempts > 1)
      report.message += "; RETRIED: the move took " + std::to_string(report.attempts) +
                        " attempts (" + report.retries.front() + ")";
  }

  static std::string lateness_figures(const TimingStats& t) {
    return "lateness p99 " + number(t.p99_us) + " us, max " + number(t.max_us) + " us over " +
           std::to_string(t.edges) + " edges; abort_lateness_us " + number(t.abort_lateness_us);
  }

  void publish_restored(image_transport::Publisher& pub, const std_msgs::Header& header,
                        const cv::Mat& image) {
    pub.publish(float_to_image(image, header, sensor_msgs::image_encodings::TYPE_32FC1));
  }

  double plan_timeout_ = 5, move_timeout_margin_ = 10, image_timeout_ = 10, psf_timeout_ = 10;
  double stamp_tolerance_ = 0.005;
  RestoreOptions restore_defaults_;
  double positioning_speed_ = 0, positioning_timeout_ = 30, position_tolerance_ = 0.001;
  int lateness_retries_ = 1;
  std::string joint_name_ = "carriage";
  std::string save_root_;

  ros::Subscriber camera_status_sub_;
  std::mutex camera_mutex_;
  bool camera_error_ = false;
  std::chrono::steady_clock::time_point camera_error_since_{};  // the newest ERROR status
  std::string camera_error_message_;

  Inbox<sensor_msgs::Image> images_, latents_;
  Inbox<PSF> psfs_;
  image_transport::Subscriber image_sub_, latent_sub_;
  ros::Subscriber psf_sub_;
  ros::ServiceClient plan_client_;
  std::unique_ptr<StageDriverClient> stage_;
  image_transport::Publisher restored_pub_, restored_expected_pub_;
  ros::Publisher report_pub_;
  SingleGoalServer<CaptureAction> server_;  // last: destroyed first, it waits for a running capture
};

}  // namespace erfinv_stage

PLUGINLIB_EXPORT_CLASS(erfinv_stage::CaptureCoordinatorNodelet, nodelet::Nodelet)
