#include "erfinv_stage/ros/capture_stream.hpp"

#include <algorithm>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/ros/conversions.hpp"
#include "erfinv_stage/timing/executed_psf.hpp"

namespace erfinv_stage {

CaptureStreamTopics::CaptureStreamTopics(ros::NodeHandle& pnh, bool mock) {
  exposed_executed_ = pnh.advertise<StageTrajectory>("exposed_executed", 2, true);
  if (!mock) return;
  exposed_ground_truth_ = pnh.advertise<StageTrajectory>("exposed_ground_truth", 2, true);
  slice_ = pnh.advertise<StageTrajectory>("ground_truth_slice", 2000);  // ~2 s of 1 ms slices
}

void CaptureStreamTopics::publish(const CaptureStreamMessages& m, const ros::Publisher& psf,
                                  const ros::Publisher& exposure) const {
  if (m.ground_truth_slice) slice_.publish(*m.ground_truth_slice);
  if (m.exposed_ground_truth) exposed_ground_truth_.publish(*m.exposed_ground_truth);
  if (m.psf) psf.publish(*m.psf);
  if (m.exposure) exposure.publish(*m.exposure);
  if (m.exposed_executed) exposed_executed_.publish(*m.exposed_executed);
}

std::string CaptureStreamTopics::publish_last_slice(CaptureStream& stream,
                                                    const MotionExecutor& executor) const {
  if (!stream.slicing()) return "";
  try {
    if (const auto last = stream.last_slice(executor)) slice_.publish(*last);
  } catch (const std::exception& e) {
    return "no last ground-truth slice: " + std::string(e.what());
  }
  return std::to_string(stream.slices()) + " ground-truth slices, " + std::to_string(stream.polls()) +
         " mid-move polls, " + number(stream.poll_seconds() * 1e3) + " ms on the worker";
}

CaptureStream::CaptureStream(std::shared_ptr<const CaptureJob> job, const StageTrajectory& goal,
                             const StageDriverParams& params, const PlanClock& clock,
                             const ros::Time& t_zero, double trigger_latency, bool mock)
    : job_(std::move(job)),
      goal_(goal),
      p_(params),
      clock_(clock),
      t_zero_(t_zero),
      latency_(trigger_latency),
      played_(job_->schedule(), clock.start_ns),
      executed_(clock, params.executed_sample_dt) {
  const bool pulse_train = !job_->schedule()->frame_rise.empty();
  early_ = !pulse_train;
  if (mock && !pulse_train) truth_ = std::make_unique<MotionResampler>(clock, params.truth_sample_dt);
}

void CaptureStream::give_up(const std::string& why) {
  gave_up_ = why;
  early_ = false;
  truth_.reset();
}

void CaptureStream::read_edges(const MotionExecutor& executor) {
  edge_buf_.clear();
  std::size_t recorded = 0;
  if (!executor.played_edges_since(played_.edges(), &edge_buf_, &recorded) || recorded < played_.edges()) {
    early_ = false;  // the servo stream, a lost record or a reset: the move's end says it all
    return;
  }
  motion_buf_.clear();
  played_.add(edge_buf_, &motion_buf_);
  executed_.add(motion_buf_);
}

bool CaptureStream::read_truth(const MotionExecutor& executor) {
  motion_buf_.clear();
  std::size_t recorded = 0;
  if (!executor.ground_truth_since(truth_read_, &motion_buf_, &recorded) || recorded < truth_read_) {
    truth_.reset();
    return false;
  }
  truth_->add(motion_buf_);
  truth_read_ = recorded;
  return true;
}

bool CaptureStream::feedback_due() {
  const auto now = std::chrono::steady_clock::now();
  if (now - last_feedback_ < std::chrono::duration<double>(p_.feedback_period)) return false;
  last_feedback_ = now;
  return true;
}

CaptureStreamMessages CaptureStream::poll(const ExecutorProgress& progress, const MotionExecutor& executor,
                                          const SendSlice& send_slice) {
  const auto t0 = std::chrono::steady_clock::now();
  CaptureStreamMessages out;
  try {
    if (early_) read_edges(executor);
    if (truth_) read_truth(executor);
    if (truth_ && t0 - last_slice_ >= std::chrono::duration<double>(p_.truth_slice_period)) {
      out.ground_truth_slice = make_slice();
      if (out.ground_truth_slice) last_slice_ = t0;
      if (out.ground_truth_slice && send_slice) {
        send_slice(*out.ground_truth_slice);
        out.ground_truth_slice.reset();
      }
    }
    const CapturePlan& plan = job_->plan();
    if (early_ && !exposure_sent_ && progress.t >= plan.exposure_end + latency_ + p_.early_exposure_margin)
      early_exposure(&out);
    if (early_ && !motion_sent_ && progress.t >= plan.exposure_end + p_.early_motion_margin) early_motion(&out);
  } catch (const std::exception& e) {
    give_up(e.what());
    out = CaptureStreamMessages{};
    out.warning = "'" + job_->id() + "': nothing more mid-move (at the move's end): " + e.what();
  }
  poll_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++polls_;
  return out;
}

ExecutedCapture CaptureStream::executed_prefix(std::vector<TrajectoryState> samples) const {
  ExecutedCapture e;
  e.samples = std::move(samples);
  e.exposed = played_.trigger_rise_ns() >= 0;
  if (e.exposed) {
    const std::int64_t fall = played_.trigger_fall_ns();
    e.exposure_start = clock_.plan_time(played_.trigger_rise_ns());
    e.exposure_end = clock_.plan_time(fall >= 0 ? fall : played_.trigger_rise_ns());
    e.exposure_start_x = played_.trigger_rise_x();
    e.exposure_end_x = played_.trigger_fall_x();
  }
  e.t_center = job_->plan().t_center;
  e.t_final = e.samples.empty() ? 0.0 : e.samples.back().t;
  return e;
}

// The exposure once the played edges fix the executed motion past the trigger's fall (and, on
// the mock, the simulated carriage past the camera's exposure end).
void CaptureStream::early_exposure(CaptureStreamMessages* out) {
  if (played_.trigger_fall_ns() < 0) return;
  if (played_.trigger_fell_on_stop()) {  // void: the move's end reports it
    early_ = false;
    return;
  }
  const double t_end = clock_.plan_time(played_.trigger_fall_ns());
  if (executed_.ready_until() < t_end) return;
  if (truth_ && truth_->ready_until() < t_end + latency_) return;
  const ExecutedCapture e = executed_prefix(executed_.states(0, executed_.ready()));
  out->exposure = to_exposure_event(e, t_zero_, p_.stage.frames.camera, goal_.trajectory_id);
  try {
    const ExecutedPsf psf = executed_psf(job_->plan(), e, p_.psf);
    out->psf = to_msg(psf.executed);
    out->psf->header.stamp = out->exposure->start;
    out->psf->header.frame_id = p_.stage.frames.camera;
    out->psf->trajectory_id = goal_.trajectory_id;
    psf_sent_ = true;
  } catch (const std::exception&) {
    // Not buildable (no profile, say): the move's end says why, with the result.
  }
  if (truth_) {
    ExecutedCapture g = e;
    g.samples = truth_->states(0, truth_->ready());
    g.exposure_start += latency_;  // when the sensor integrated, as the final ground truth
    g.exposure_end += latency_;
    g.t_final = g.samples.back().t;
    out->exposed_ground_truth = to_msg(g, goal_);
    out->exposed_ground_truth->header.stamp = t_zero_;
    out->exposed_ground_truth->header.frame_id = p_.stage.frames.stage_base;
  }
  exposure_sent_ = true;
}

// The executed motion up to the first sample at or past exposure end + early_motion_margin.
void CaptureStream::early_motion(CaptureStreamMessages* out) {
  if (played_.stopping() || played_.trigger_fall_ns() < 0) {
    if (played_.stopping()) motion_sent_ = true;  // not the move ~executed will show: none early
    return;
  }
  const double t_cut = job_->plan().exposure_end + p_.early_motion_margin;
  if (executed_.ready_until() < t_cut) return;
  std::vector<TrajectoryState> samples = executed_.states(0, executed_.ready());
  const auto past = std::find_if(samples.begin(), samples.end(),
                                 [&](const TrajectoryState& s) { return s.t >= t_cut; });
  samples.erase(past + 1, samples.end());
  out->exposed_executed = to_msg(executed_prefix(std::move(samples)), goal_);
  out->exposed_executed->header.stamp = t_zero_;
  out->exposed_executed->header.frame_id = p_.stage.frames.stage_base;
  motion_sent_ = true;
}

// Positions only (v and a empty, which StageTrajectory allows): they are final two grid
// samples before v and a are, and the mock camera needs no more.
std::optional<StageTrajectory> CaptureStream::make_slice() {
  MotionResampler::Positions p = truth_->next_positions();
  if (p.t.empty()) return std::nullopt;
  const StepSchedule& s = *job_->schedule();
  const CapturePlan& plan = job_->plan();
  ExecutedCapture e;
  e.exposed = s.has_trigger;
  e.exposure_start = s.trigger_rise + latency_;  // planned, as the camera will see it
  e.exposure_end = s.trigger_fall + latency_;
  e.exposure_start_x = plan.move.state(s.trigger_rise).x;
  e.exposure_end_x = plan.move.state(s.trigger_fall).x;
  e.t_center = plan.t_center;
  e.t_final = p.t.back();
  StageTrajectory msg = to_msg(e, goal_);
  msg.t = std::move(p.t);
  msg.x = std::move(p.x);
  msg.header.stamp = t_zero_;
  msg.header.frame_id = p_.stage.frames.stage_base;
  ++slices_;
  return msg;
}

std::optional<StageTrajectory> CaptureStream::last_slice(const MotionExecutor& executor) {
  if (!truth_) return std::nullopt;
  if (!read_truth(executor)) return std::nullopt;
  truth_->finish(job_->plan().move.t_end());
  return make_slice();
}

}  // namespace erfinv_stage
