#include "erfinv_stage/ros/capture_sequence.hpp"

#include <boost/make_shared.hpp>

#include <cmath>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/experiment/capture_evaluation.hpp"
#include "erfinv_stage/experiment/save_dir.hpp"
#include "erfinv_stage/ros/capture_action.hpp"
#include "erfinv_stage/ros/conversions.hpp"
#include "erfinv_stage/ros/image_conversions.hpp"
#include "erfinv_stage/ros/ros_time.hpp"

namespace erfinv_stage {
namespace {

double ms_between(const ros::Time& a, const ros::Time& b) { return (b - a).toSec() * 1e3; }

std::string lateness_figures(const TimingStats& t) {
  return "lateness p99 " + number(t.p99_us) + " us, max " + number(t.max_us) + " us over " +
         std::to_string(t.edges) + " edges; abort_lateness_us " + number(t.abort_lateness_us);
}

}  // namespace

CaptureSequence::CaptureSequence(ros::NodeHandle& nh, const std::string& joint,
                                 CaptureSequenceConfig config, Hooks hooks)
    : config_(std::move(config)),
      hooks_(std::move(hooks)),
      plan_client_(nh.serviceClient<PlanCapture>("planner/plan")),
      stage_(std::make_unique<StageDriverClient>(nh, joint)) {}

void CaptureSequence::on_image(const sensor_msgs::ImageConstPtr& msg) {
  images_.push(boost::make_shared<Arrived>(Arrived{msg, ros::Time::now()}));
}
void CaptureSequence::on_latent(const sensor_msgs::ImageConstPtr& msg) { latents_.push(msg); }
void CaptureSequence::on_psf(const PSF::ConstPtr& msg) { psfs_.push(msg); }

void CaptureSequence::on_camera_status(const diagnostic_msgs::DiagnosticStatus& m) {
  std::lock_guard<std::mutex> lock(camera_mutex_);
  camera_error_ = m.level >= diagnostic_msgs::DiagnosticStatus::ERROR;
  if (camera_error_) {
    camera_error_since_ = std::chrono::steady_clock::now();
    camera_error_message_ = m.message;
  }
}

void CaptureSequence::stop_stage() { stage_->stop(); }

void CaptureSequence::check_cancel(const std::string& phase) const {
  if (hooks_.cancel_requested()) throw CaptureFailed("cancelled by the client during " + phase);
  if (hooks_.stopping()) throw CaptureFailed("shutting down during " + phase);
}

std::string CaptureSequence::camera_lost() const {
  std::lock_guard<std::mutex> lock(camera_mutex_);
  return camera_error_since_ >= move_begin_ ? camera_error_message_ : std::string();
}

ExecuteTrajectoryResultConstPtr CaptureSequence::plan_and_move(const CaptureGoal& goal,
                                                               PlanCapture& plan,
                                                               CaptureReport& report) {
  // A move the driver aborted for lateness is planned afresh (a trajectory id of its own: the
  // camera and the motion estimator key their work by it) and tried again.
  CapturePhaseTimes& ms = report.phase_ms;
  ms.plan = ms.positioning = ms.move = 0;
  const auto& stop = hooks_.stopping;
  for (report.attempts = 1;; ++report.attempts) {
    feedback(CapturePhase::Planning);
    ros::Time t = ros::Time::now();
    if (!plan_client_.waitForExistence(ros::Duration(config_.plan_timeout)))
      throw CaptureFailed("planning: service " + plan_client_.getService() +
                          " not available within " + number(config_.plan_timeout) + " s");
    plan = PlanCapture();
    plan.request.spec = goal.spec;
    if (!plan_client_.call(plan))
      throw CaptureFailed("planning: the call to " + plan_client_.getService() + " failed");
    if (!plan.response.success) throw CaptureFailed("planning: " + plan.response.message);
    const StageTrajectory& traj = plan.response.trajectory;
    record_plan(traj, report);
    ms.plan += ms_between(t, ros::Time::now());
    check_cancel("planning");

    // the driver runs a plan only from where the carriage is
    if (!stage_->is_at(traj.x.front(), config_.position_tolerance)) {
      feedback(CapturePhase::Positioning);
      t = ros::Time::now();
      // A positioning move stopped for lateness is tried again from where it came to rest, as
      // often as a capture move (lateness_retries): nothing is exposed, so nothing is lost.
      for (int tries = 1;; ++tries) {
        try {
          stage_->move_to(traj.x.front(), config_.positioning_speed, config_.plan_timeout,
                          config_.positioning_timeout, stop);
          break;
        } catch (const PositioningAbortedLate& e) {
          const std::string why = "positioning to x0, attempt " + std::to_string(tries) + " aborted for lateness: " + e.what();
          if (tries > config_.lateness_retries) throw CaptureFailed(why);
          report.retries.push_back(why);
          ROS_WARN_STREAM("capture " << traj.trajectory_id << ": RETRY: " << why << "; trying again (lateness_retries "
                                     << config_.lateness_retries << ")");
        } catch (const std::runtime_error& e) {
          throw CaptureFailed(std::string("positioning to x0: ") + e.what());
        }
      }
      ms.positioning += ms_between(t, ros::Time::now());
    }
    check_cancel("positioning");

    feedback(CapturePhase::Moving);
    {
      std::lock_guard<std::mutex> lock(camera_mutex_);
      if (camera_error_) throw CaptureFailed("camera not ready (nothing moved): " + camera_error_message_);
      move_begin_ = std::chrono::steady_clock::now();
    }
    images_.clear();
    latents_.clear();
    psfs_.clear();
    t = ros::Time::now();
    try {
      auto moved = stage_->execute(
          traj, config_.plan_timeout, config_.move_timeout_margin,
          // by value: a late feedback must not reach this frame after it has returned.
          // Exposing: the driver's plan time lies in the exposure window; progress: edges played.
          [feedback = hooks_.feedback, start = traj.exposure_start, end = traj.exposure_end](
              const ExecuteTrajectoryFeedbackConstPtr& fb) {
            feedback(move_progress(fb->progress, fb->t >= start && fb->t <= end));
          },
          stop);
      ms.move += ms_between(t, ros::Time::now());
      return moved;
    } catch (const MoveFailed& e) {
      ms.move += ms_between(t, ros::Time::now());
      report.timing = e.result->timing;
      if (!e.result->timing.aborted_late) throw CaptureFailed("moving: " + std::string(e.what()));
      const std::string why = "aborted for lateness (" + lateness_figures(e.result->timing) +
                              "): " + e.what();
      if (static_cast<int>(report.attempts) > config_.lateness_retries)
        throw CaptureFailed("moving: attempt " + std::to_string(report.attempts) + " of " +
                            std::to_string(config_.lateness_retries + 1) + " " + why);
      report.retries.push_back("attempt " + std::to_string(report.attempts) + " " + why);
      ROS_WARN_STREAM("capture " << traj.trajectory_id << ": RETRY: attempt " << report.attempts
                                 << " " << why << "; trying again (lateness_retries "
                                 << config_.lateness_retries << ")");
    } catch (const std::runtime_error& e) {
      throw CaptureFailed("moving: " + std::string(e.what()));
    }
  }
}

void CaptureSequence::run(const CaptureGoal& goal, const RestoreOptions& defaults,
                          CaptureReport& report) {
  const auto& stop = hooks_.stopping;
  RestoreOptions restore = restore_options(goal, defaults);  // nothing moves for a bad goal
  restore.cancelled = stop;                                   // polled between RL iterations
  CapturePhaseTimes& ms = report.phase_ms;

  PlanCapture plan;
  const ExecuteTrajectoryResultConstPtr moved = plan_and_move(goal, plan, report);
  const ros::Time moved_at = ros::Time::now();
  check_cancel("moving");
  const StageTrajectory& traj = plan.response.trajectory;
  report.timing = moved->timing;
  report.exposure = moved->exposure;
  const ros::Time exposure_end = moved->exposure.end;
  ms.move_after_exposure = ms_between(exposure_end, moved_at);

  // ---- image ----
  feedback(CapturePhase::Exposing);
  const ros::Time start = moved->exposure.start;
  // A camera/status ERROR since the move began (the camera lost) ends the wait with its reason.
  const auto image = images_.wait_for(
      [&](const Arrived& m) {
        return std::abs(seconds_between(m.image->header.stamp, start)) <= config_.stamp_tolerance;
      },
      config_.image_timeout, [&] { return stop() || !camera_lost().empty(); });
  check_cancel("exposing");
  if (!image && !camera_lost().empty())
    throw CaptureFailed("image: the camera was lost during the capture: " + camera_lost());
  if (!image)
    throw CaptureFailed("image: no exposure on camera/image_raw stamped at the exposure start " +
                        number(start.toSec()) + " s within " + number(config_.image_timeout) +
                        " s of the move's end");
  ms.image = ms_between(exposure_end, image->at);
  const sensor_msgs::Image& image_msg = *image->image;
  const cv::Mat blurred = image_to_float_mono(image_msg);
  // The mock camera's latent view comes with the exposure; a real camera has none.
  const auto latent_msg = latents_.wait_for(
      [&](const sensor_msgs::Image& m) {
        return seconds_between(m.header.stamp, start) >= -config_.stamp_tolerance &&
               seconds_between(m.header.stamp, exposure_end) <= config_.stamp_tolerance;
      },
      0.5, stop);
  cv::Mat latent;
  if (latent_msg) latent = image_to_float_mono(*latent_msg);
  if (!latent.empty() && latent.size() != blurred.size()) latent.release();

  // ---- estimating: the executed PSF is the baseline; a measured one must beat it ----
  feedback(CapturePhase::Estimating);
  ros::Time t = ros::Time::now();
  report.psf_l1_executed_vs_planned = moved->psf_l1_executed_vs_planned;
  report.psf_l1_exceeded = moved->psf_l1_exceeded;
  std::vector<NamedPsf> psfs{{"expected", from_msg(plan.response.psf).kernel}};
  if (!moved->psf.kernel.empty()) psfs.push_back({"executed", from_msg(moved->psf).kernel});
  report.psf_used = psfs.back().source;
  report.psf_used_reason = moved->psf.kernel.empty() ? "the stage driver sent no executed PSF"
                                                     : "refinement not asked for";
  report.psf_sources.push_back("expected");
  if (psfs.size() > 1) report.psf_sources.push_back("executed");
  ms.estimate = 0;
  if (goal.refine_psf) {
    const auto psf = psfs_.wait_for(
        [&](const PSF& m) { return m.trajectory_id == traj.trajectory_id; }, config_.psf_timeout, stop);
    check_cancel("estimating");
    if (!psf)
      throw CaptureFailed("estimating: no PSF on motion_estimator/psf for trajectory " +
                          traj.trajectory_id + " within " + number(config_.psf_timeout) + " s");
    ms.estimate = ms_between(t, ros::Time::now());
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

  // ---- deblurring with the PSF used, publishing, then the comparisons ----
  // ~restored is what the lab waits for: it goes out before the other PSFs' restorations.
  feedback(CapturePhase::Deblurring);
  t = ros::Time::now();
  const NamedPsf used = psfs.back();
  psfs.pop_back();
  CaptureEvaluation eval = evaluate_capture(blurred, latent, {used}, restore);
  check_cancel("deblurring");
  if (eval.restorations.empty()) throw CaptureFailed("deblurring: the restoration was stopped");
  ms.deblur = ms_between(t, ros::Time::now());
  t = ros::Time::now();
  hooks_.publish_restored(image_msg.header, eval.restorations.back().image);
  const ros::Time restored = ros::Time::now();
  ms.publish = ms_between(t, restored);
  ms.exposure_end_to_restored = ms_between(exposure_end, restored);

  // The planned (and executed) PSFs' restorations, for the report's comparison; a cancel stops
  // them between RL iterations (restore.cancelled) and fails the capture, ~restored being out.
  // The phase's start is stamped on the clock of `restored`: the report shows the order.
  const ros::Time compare_begin = ros::Time::now();
  ms.exposure_end_to_compare = ms_between(exposure_end, compare_begin);
  ms.compare = 0;
  if (!psfs.empty()) {
    feedback(CapturePhase::Comparing);
    CaptureEvaluation compared = evaluate_capture(blurred, latent, psfs, restore);
    check_cancel("comparing");
    if (compared.cancelled) throw CaptureFailed("comparing: the restoration was stopped");
    compared.restorations.push_back(std::move(eval.restorations.back()));
    eval = std::move(compared);  // expected first, the PSF used last, as the report reads them
  }
  record_evaluation(eval, report);
  hooks_.publish_expected(image_msg.header, eval.restorations.front().image);
  ms.compare = ms_between(compare_begin, ros::Time::now());

  ms.save = 0;
  if (!goal.save_dir.empty()) {
    t = ros::Time::now();
    report.saved_files = save_capture_images(
        confine_save_dir(config_.save_root, goal.save_dir).string(), blurred, latent, eval);
    ms.save = ms_between(t, ros::Time::now());
  }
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

}  // namespace erfinv_stage
