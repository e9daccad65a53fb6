#include "erfinv_stage/ros/capture_outcome.hpp"

#include <cmath>
#include <limits>

#include "erfinv_stage/ros/conversions.hpp"
#include "erfinv_stage/timing/executed_psf.hpp"

namespace erfinv_stage {

CaptureOutcome capture_outcome(const CaptureJob& job, const JobReport& rep,
                               const StageTrajectory& goal, const StageDriverParams& p,
                               const ros::Time& t_zero, double trigger_latency) {
  CaptureOutcome out;
  ExecuteTrajectoryResult& res = out.result = to_msg(rep);
  const std::string& base = p.stage.frames.stage_base;
  const ExecutedCapture executed =
      executed_capture(job.plan(), rep.motion, rep.execution, rep.clock, p.executed_sample_dt);
  res.executed = to_msg(executed, goal);
  res.executed.header.stamp = t_zero;
  res.executed.header.frame_id = base;
  res.psf_l1_executed_vs_planned = std::numeric_limits<double>::quiet_NaN();
  if (executed.exposed) {
    res.exposure = to_exposure_event(executed, t_zero, p.stage.frames.camera, goal.trajectory_id);
    out.exposed = rep.execution.valid;  // an aborted exposure is void
    try {
      const ExecutedPsf psf = executed_psf(job.plan(), executed, p.psf);
      res.psf = to_msg(psf.executed);
      res.psf.header.stamp = res.exposure.start;
      res.psf.header.frame_id = p.stage.frames.camera;
      res.psf.trajectory_id = goal.trajectory_id;
      res.psf_l1_executed_vs_planned = psf.l1;
      res.psf_l1_exceeded = psf.exceeds;
    } catch (const std::exception& e) {
      out.psf_error = e.what();
    }
  } else {
    out.psf_error = "not exposed";
  }
  if (!rep.ground_truth.empty()) {
    ExecutedCapture truth =
        executed_capture(job.plan(), rep.ground_truth, rep.execution, rep.clock, p.executed_sample_dt);
    truth.exposure_start += trigger_latency;
    truth.exposure_end += trigger_latency;
    out.ground_truth = to_msg(truth, goal);
    out.ground_truth->header = res.executed.header;
  }
  return out;
}

std::optional<EarlyExposure> early_exposure(const CaptureJob& job,
                                            const std::vector<MockExposure>& exposures,
                                            const std::vector<MotionSample>& truth,
                                            const PlanClock& clock, const StageTrajectory& goal,
                                            const StageDriverParams& p, const ros::Time& t_zero,
                                            double trigger_latency) {
  if (!job.schedule()->frame_rise.empty() || exposures.empty() || truth.empty()) return std::nullopt;
  const MockExposure& shot = exposures.front();
  if (shot.rise_ns < 0 || shot.fall_ns < 0 || truth.back().t_ns < shot.end_ns) return std::nullopt;
  ExecutedCapture e;
  e.exposure_start = clock.plan_time(shot.rise_ns);
  e.exposure_end = clock.plan_time(shot.fall_ns);
  // A stop drops the trigger before its planned fall: that exposure is void, it waits for the end.
  if (e.exposure_end < job.schedule()->trigger_fall - 1e-6) return std::nullopt;
  e.samples = resample_motion(truth, clock, clock.plan_time(truth.front().t_ns), p.executed_sample_dt);
  e.exposed = true;
  const CapturePlan& plan = job.plan();
  e.exposure_start_x = plan.move.state(e.exposure_start).x;
  e.exposure_end_x = plan.move.state(e.exposure_end).x;
  e.t_center = plan.t_center;
  e.t_final = e.samples.back().t;
  EarlyExposure out;
  out.exposure = to_exposure_event(e, t_zero, p.stage.frames.camera, goal.trajectory_id);
  e.exposure_start += trigger_latency;  // when the sensor integrated, as the final ground truth
  e.exposure_end += trigger_latency;
  out.ground_truth = to_msg(e, goal);
  out.ground_truth.header.stamp = t_zero;
  out.ground_truth.header.frame_id = p.stage.frames.stage_base;
  return out;
}

}  // namespace erfinv_stage
