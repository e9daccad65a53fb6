#include "erfinv_stage/ros/capture_sequence.hpp"

#include <boost/make_shared.hpp>

#include <atomic>
#include <cmath>
#include <future>
#include <optional>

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
void CaptureSequence::on_exposure(const ExposureEvent::ConstPtr& msg) { exposures_.push(msg); }
void CaptureSequence::on_executed_psf(const PSF::ConstPtr& msg) { executed_psfs_.push(msg); }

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

// The move, run by StageDriverClient::execute on a thread of its own (which keeps the heartbeat
// going while the coordinator deblurs). Destroying it before the result came (a failure or a
// cancel meanwhile) cancels the goal and waits until the driver has ended it.
class CaptureSequence::MoveInFlight {
 public:
  MoveInFlight(StageDriverClient& stage, const StageTrajectory& traj, const CaptureSequenceConfig& c,
               StageDriverClient::Feedback feedback, std::function<bool()> stop)
      : sent_(ros::Time::now()) {
    result_ = std::async(std::launch::async, [this, &stage, traj, wait = c.plan_timeout,
                                              margin = c.move_timeout_margin, feedback, stop] {
                struct Stamp {
                  ros::Time& t;
                  ~Stamp() { t = ros::Time::now(); }
                } at_end{ended_};
                return stage.execute(traj, wait, margin, feedback,
                                     [this, &stop] { return abandon_.load() || stop(); });
              }).share();
  }
  MoveInFlight(const MoveInFlight&) = delete;
  MoveInFlight& operator=(const MoveInFlight&) = delete;
  ~MoveInFlight() {
    abandon_ = true;
    result_.wait();
  }
  bool done() const { return result_.wait_for(std::chrono::seconds(0)) == std::future_status::ready; }
  // Waits for the result (null: stopped); MoveFailed as execute threw it, other failures as
  // CaptureFailed. Adds the move's time (goal sent -> result) to `move_ms` once.
  ExecuteTrajectoryResultConstPtr result(double& move_ms) {
    result_.wait();
    if (!counted_) move_ms += ms_between(sent_, ended_);
    counted_ = true;
    try {
      return result_.get();
    } catch (const MoveFailed&) {
      throw;
    } catch (const std::runtime_error& e) {
      throw CaptureFailed("moving: " + std::string(e.what()));
    }
  }
  ros::Time ended() const { return ended_; }  // once done()

 private:
  std::atomic<bool> abandon_{false};
  bool counted_ = false;
  ros::Time sent_, ended_;
  std::shared_future<ExecuteTrajectoryResultConstPtr> result_;
};

void CaptureSequence::plan_and_position(const CaptureGoal& goal, PlanCapture& plan,
                                        CaptureReport& report) {
  CapturePhaseTimes& ms = report.phase_ms;
  const auto& stop = hooks_.stopping;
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
}

CaptureSequence::Restored CaptureSequence::move_and_restore(const CaptureGoal& goal,
                                                            const PlanCapture& plan,
                                                            const RestoreOptions& options,
                                                            CaptureReport& report, bool& published) {
  const StageTrajectory& traj = plan.response.trajectory;
  CapturePhaseTimes& ms = report.phase_ms;
  const auto& stop = hooks_.stopping;
  feedback(CapturePhase::Moving);
  {
    std::lock_guard<std::mutex> lock(camera_mutex_);
    if (camera_error_) throw CaptureFailed("camera not ready (nothing moved): " + camera_error_message_);
    move_begin_ = std::chrono::steady_clock::now();
  }
  images_.clear();
  latents_.clear();
  psfs_.clear();
  exposures_.clear();
  executed_psfs_.clear();
  // Once the exposure is being restored mid-move, the move's feedback no longer sets the phase
  // (the fraction never goes back within a capture).
  const auto restoring = std::make_shared<std::atomic<bool>>(false);
  MoveInFlight move(
      *stage_, traj, config_,
      // by value: a late feedback must not reach this frame after it has returned.
      // Exposing: the driver's plan time lies in the exposure window; progress: edges played.
      [feedback = hooks_.feedback, restoring, start = traj.exposure_start, end = traj.exposure_end](
          const ExecuteTrajectoryFeedbackConstPtr& fb) {
        if (!*restoring) feedback(move_progress(fb->progress, fb->t >= start && fb->t <= end));
      },
      stop);
  const auto moved = [&] {
    const ExecuteTrajectoryResultConstPtr r = move.result(ms.move);
    check_cancel("moving");  // null: the stop held
    return r;
  };

  // The exposure event mid-move; without it (or once the move has ended) the move's result.
  const auto early = exposures_.wait(
      [&](const ExposureEvent& e) { return e.trajectory_id == traj.trajectory_id; },
      Inbox<ExposureEvent>::deadline_in(traj.t_final + config_.move_timeout_margin),
      [&] { return stop() || move.done(); });
  check_cancel("moving");
  std::optional<Restored> out;
  if (early) {
    *restoring = true;
    out = restore(goal, plan, *early, [&]() -> PSF {
      // stage_driver/psf of this move, else (a driver that sends it at the end) the result's
      const auto psf = executed_psfs_.wait(
          [&](const PSF& m) { return m.trajectory_id == traj.trajectory_id; },
          Inbox<PSF>::deadline_in(traj.t_final + config_.move_timeout_margin),
          [&] { return stop() || move.done(); });
      check_cancel("estimating");
      return psf ? *psf : moved()->psf;
    }, options, report);
    published = true;
  }
  const ExecuteTrajectoryResultConstPtr result = moved();
  report.timing = result->timing;
  report.psf_l1_executed_vs_planned = result->psf_l1_executed_vs_planned;
  report.psf_l1_exceeded = result->psf_l1_exceeded;
  if (!out) {
    out = restore(goal, plan, result->exposure, [&] { return result->psf; }, options, report);
    published = true;
  }
  ms.move_after_exposure = ms_between(report.exposure.end, move.ended());
  return std::move(*out);
}

CaptureSequence::Restored CaptureSequence::restore(const CaptureGoal& goal, const PlanCapture& plan,
                                                   const ExposureEvent& exposure,
                                                   const std::function<PSF()>& executed_psf,
                                                   const RestoreOptions& options,
                                                   CaptureReport& report) {
  const auto& stop = hooks_.stopping;
  const StageTrajectory& traj = plan.response.trajectory;
  CapturePhaseTimes& ms = report.phase_ms;
  report.exposure = exposure;
  const ros::Time exposure_end = exposure.end;
  Restored out;

  // ---- image ----
  feedback(CapturePhase::Exposing);
  const ros::Time start = exposure.start;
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
                        " s of the exposure event");
  ms.image = ms_between(exposure_end, image->at);
  out.image = image->image;
  out.blurred = image_to_float_mono(*out.image);
  // The mock camera's latent view comes with the exposure; a real camera has none.
  const auto latent_msg = latents_.wait_for(
      [&](const sensor_msgs::Image& m) {
        return seconds_between(m.header.stamp, start) >= -config_.stamp_tolerance &&
               seconds_between(m.header.stamp, exposure_end) <= config_.stamp_tolerance;
      },
      0.5, stop);
  if (latent_msg) out.latent = image_to_float_mono(*latent_msg);
  if (!out.latent.empty() && out.latent.size() != out.blurred.size()) out.latent.release();

  // ---- estimating: the executed PSF is the baseline; a measured one must beat it ----
  feedback(CapturePhase::Estimating);
  const ros::Time t_estimate = ros::Time::now();
  const PSF executed = executed_psf();
  std::vector<NamedPsf>& psfs = out.others;
  psfs = {{"expected", from_msg(plan.response.psf).kernel}};
  if (!executed.kernel.empty()) psfs.push_back({"executed", from_msg(executed).kernel});
  report.psf_used = psfs.back().source;
  report.psf_used_reason = executed.kernel.empty() ? "the stage driver sent no executed PSF"
                                                   : "refinement not asked for";
  report.psf_sources = {"expected"};
  if (psfs.size() > 1) report.psf_sources.push_back("executed");
  report.unobservable.clear();
  if (goal.refine_psf) {
    const auto psf = psfs_.wait_for(
        [&](const PSF& m) { return m.trajectory_id == traj.trajectory_id; }, config_.psf_timeout, stop);
    check_cancel("estimating");
    if (!psf)
      throw CaptureFailed("estimating: no PSF on motion_estimator/psf for trajectory " +
                          traj.trajectory_id + " within " + number(config_.psf_timeout) + " s");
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
  ms.estimate = ms_between(t_estimate, ros::Time::now());

  // ---- deblurring with the PSF used, publishing ----
  // ~restored is what the lab waits for: it goes out before the other PSFs' restorations.
  feedback(CapturePhase::Deblurring);
  ros::Time t = ros::Time::now();
  const NamedPsf used = psfs.back();
  psfs.pop_back();
  out.eval = evaluate_capture(out.blurred, out.latent, {used}, options);
  check_cancel("deblurring");
  if (out.eval.restorations.empty()) throw CaptureFailed("deblurring: the restoration was stopped");
  ms.deblur = ms_between(t, ros::Time::now());
  t = ros::Time::now();
  hooks_.publish_restored(out.image->header, out.eval.restorations.back().image);
  const ros::Time restored = ros::Time::now();
  ms.publish = ms_between(t, restored);
  ms.exposure_end_to_restored = ms_between(exposure_end, restored);
  return out;
}

void CaptureSequence::run(const CaptureGoal& goal, const RestoreOptions& defaults,
                          CaptureReport& report) {
  RestoreOptions restore = restore_options(goal, defaults);  // nothing moves for a bad goal
  restore.cancelled = hooks_.stopping;                        // polled between RL iterations
  CapturePhaseTimes& ms = report.phase_ms;
  ms.plan = ms.positioning = ms.move = 0;

  // A move the driver aborted for lateness is planned afresh (a trajectory id of its own: the
  // camera and the motion estimator key their work by it) and tried again.
  PlanCapture plan;
  Restored r;
  for (report.attempts = 1;; ++report.attempts) {
    plan_and_position(goal, plan, report);
    bool published = false;
    try {
      r = move_and_restore(goal, plan, restore, report, published);
      break;
    } catch (const MoveFailed& e) {
      const std::string& id = plan.response.trajectory.trajectory_id;
      const std::string after = published ? " after ~restored went out" : "";
      report.timing = e.result->timing;
      if (!e.result->timing.aborted_late) throw CaptureFailed("moving" + after + ": " + e.what());
      const std::string why = "aborted for lateness" + after + " (" +
                              lateness_figures(e.result->timing) + "): " + e.what();
      if (static_cast<int>(report.attempts) > config_.lateness_retries)
        throw CaptureFailed("moving: attempt " + std::to_string(report.attempts) + " of " +
                            std::to_string(config_.lateness_retries + 1) + " " + why);
      report.retries.push_back("attempt " + std::to_string(report.attempts) + " " + why);
      ROS_WARN_STREAM("capture " << id << ": RETRY: attempt " << report.attempts << " " << why
                                 << "; trying again (lateness_retries " << config_.lateness_retries << ")");
    }
  }
  const cv::Mat& blurred = r.blurred;
  const cv::Mat& latent = r.latent;
  CaptureEvaluation& eval = r.eval;
  const ros::Time exposure_end = report.exposure.end;

  // The planned (and executed) PSFs' restorations, for the report's comparison; a cancel stops
  // them between RL iterations (restore.cancelled) and fails the capture, ~restored being out.
  // The phase's start is stamped on the clock of `restored`: the report shows the order.
  const ros::Time compare_begin = ros::Time::now();
  ms.exposure_end_to_compare = ms_between(exposure_end, compare_begin);
  ms.compare = 0;
  if (!r.others.empty()) {
    feedback(CapturePhase::Comparing);
    CaptureEvaluation compared = evaluate_capture(blurred, latent, r.others, restore);
    check_cancel("comparing");
    if (compared.cancelled) throw CaptureFailed("comparing: the restoration was stopped");
    compared.restorations.push_back(std::move(eval.restorations.back()));
    eval = std::move(compared);  // expected first, the PSF used last, as the report reads them
  }
  record_evaluation(eval, report);
  hooks_.publish_expected(r.image->header, eval.restorations.front().image);
  ms.compare = ms_between(compare_begin, ros::Time::now());

  ms.save = 0;
  if (!goal.save_dir.empty()) {
    const ros::Time t = ros::Time::now();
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
