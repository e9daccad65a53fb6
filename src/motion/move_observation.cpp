#include "erfinv_stage/motion/move_observation.hpp"

#include <algorithm>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "erfinv_stage/core/sampled_segment.hpp"

namespace erfinv_stage {
namespace {
constexpr double kContinuationDt = 0.001;  // s: the plan's samples beyond a played-so-far model
constexpr double kDrain = 0.05;            // s without a frame after the echo (see due)
}  // namespace

void MoveObservationOptions::validate() const {
  MotionSequence check(tracker);  // throws InvalidArgument for bad tracker options
  geometry.validate();
  require_in_range("frame_time_offset", frame_time_offset, -1.0, 1.0);
  require_in_range("settle_time", settle_time, 0.01, 60.0);
  require_in_range("stream_margin", stream_margin, 0.0, 10.0);
  require_in_range("max_wait", max_wait, 0.1, 600.0);
}

MoveObservation::MoveObservation(CommandedMove move, const MoveObservationOptions& options,
                                 double wall_now)
    : move_(std::move(move)),
      options_(options),
      sequence_(options.tracker),
      last_frame_(wall_now) {
  options_.validate();
  if (move_.plan) move_.t_final = move_.plan->t_final;
}

bool MoveObservation::add_frame(double t_stamp, const cv::Mat& image, double wall_now) {
  const double t = t_stamp + options_.frame_time_offset;
  const double latency = options_.estimate.fit.max_latency;
  if (t < -latency || t > move_.t_final + latency) {
    ++frames_off_move_;
    return false;
  }
  sequence_.add_frame(t, image);  // an unreadable (empty) image is tracked as lost
  ++frames_added_;
  last_frame_ = wall_now;
  if (t_stamp > last_stamp_) {
    if (last_stamp_ > -HUGE_VAL) frame_period_ = t_stamp - last_stamp_;
    last_stamp_ = t_stamp;
  }
  if (exposure_ && t_stamp > exposure_->end) passed_exposure_ = true;
  return true;
}

void MoveObservation::set_exposure(double start, double end, std::size_t frame_pulses) {
  exposure_ = Exposure{start, end};
  frame_pulses_ = frame_pulses;
}

bool MoveObservation::set_executed_motion(std::vector<TrajectoryState> samples, bool played_so_far) {
  if (executed_motion_) return false;
  const SampledSegment played(samples);  // throws for samples it refuses, before anything changes
  double end = HUGE_VAL;
  if (played_so_far) {
    end = played.t_end();
    if (move_.plan && move_.plan->move.t_end() > end) {
      // Beyond the last played sample: the plan, continued from where the carriage was.
      const Trajectory& plan = move_.plan->move;
      const double dx = samples.back().x - plan.state(end).x;
      for (const TrajectoryState& p : plan.sample(kContinuationDt))
        if (p.t > end) samples.push_back({p.t, p.x + dx, p.v, p.a});
    }
  }
  executed_motion_ = Trajectory({std::make_shared<SampledSegment>(std::move(samples))});
  model_end_ = end;
  return true;
}

void MoveObservation::camera_done(double wall_now) {
  camera_done_ = true;
  last_frame_ = wall_now;  // the quiet time (and the drain) count from the echo
}

MoveObservation::Due MoveObservation::due(double plan_now, double wall_now) {
  // Early: everything the estimate uses is in, whether the move has ended or not.
  if (options_.early_estimate && exposure_ && executed_psf_ && executed_motion_) {
    const double window_end = exposure_->end + options_.stream_margin;
    // The echo follows the camera's last frame, but that frame may still wait in the stream's
    // callback queue (another thread): the echo ends the stream once no frame came for kDrain.
    // No drain is needed once the window's last frame on the stream's grid is in: the frames
    // of one topic come in order, so every earlier one is in too.
    const bool drained = camera_done_ && wall_now - last_frame_ >= kDrain;
    const bool last_of_window = camera_done_ && frame_period_ > 0 && last_stamp_ + frame_period_ > window_end;
    if (model_end_ >= window_end &&
        (drained || last_of_window || last_stamp_ > window_end))
      return {true, "", true};
  }
  if (plan_now < move_.t_final) return {};
  if (!ended_) ended_ = wall_now;
  // Quiet: no frame for a while, counted from the move's end at the earliest.
  const double quiet = wall_now - std::max(last_frame_, *ended_);
  const bool all_came = frame_pulses_ > 0 ? frames_added_ >= frame_pulses_ : passed_exposure_;
  if (exposure_ && quiet >= options_.settle_time && (all_came || camera_done_))
    return {true, ""};
  if (quiet > options_.max_wait) return {true, exposure_ ? "" : "no exposure event for the move"};
  return {};
}

MoveResult MoveObservation::finish(const std::string& problem) const {
  MoveResult r;
  if (!exposure_) return r;
  r.has_exposure = true;
  r.window = ExposureWindow{exposure_->start, exposure_->end, move_.x_eps};
  if (!move_.plan) {
    r.estimate.status = MotionStatus::InvalidInput;
    r.estimate.reason = "the commanded plan could not be rebuilt: " + move_.plan_error;
    return r;
  }
  const Trajectory& model = executed_motion_ ? *executed_motion_ : move_.plan->move;
  r.estimate = sequence_.estimate(model, r.window, options_.geometry, options_.estimate,
                                  executed_motion_ ? &move_.plan->move : nullptr);
  if (!problem.empty() && r.estimate.ok()) r.estimate.reason = problem;
  const Psf baseline = executed_psf_ ? *executed_psf_
                                     : psf_from_profile(*move_.plan->profile, options_.geometry.capture.px_per_mm,
                                                        options_.geometry.capture.angle_deg, PsfSource::Expected);
  r.psf = choose_psf(r.estimate, baseline);
  return r;
}

}  // namespace erfinv_stage
