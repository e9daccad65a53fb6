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
        executed_capture(job.plan(), rep.ground_truth, rep.execution, rep.clock, p.truth_sample_dt);
    truth.exposure_start += trigger_latency;
    truth.exposure_end += trigger_latency;
    out.ground_truth = to_msg(truth, goal);
    out.ground_truth->header = res.executed.header;
  }
  return out;
}

}  // namespace erfinv_stage
