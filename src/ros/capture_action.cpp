#include "erfinv_stage/ros/capture_action.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdlib>

#include "erfinv_stage/experiment/save_dir.hpp"

namespace erfinv_stage {

RestoreOptions restore_options(const CaptureGoal& goal, const RestoreOptions& defaults) {
  RestoreOptions o = defaults;
  if (goal.iterations > 0)
    o.iterations = static_cast<int>(std::min<uint32_t>(goal.iterations, INT_MAX));
  if (!goal.boundary.empty()) o.boundary = parse_rl_boundary(goal.boundary);
  if (goal.damping != 0) o.damping = goal.damping;
  o.accelerate = o.accelerate || goal.accelerate;
  validate(o);
  return o;
}

std::string capture_goal_problem(const CaptureGoal& goal, const RestoreOptions& defaults,
                                 const std::string& save_root) {
  try {
    restore_options(goal, defaults);
    if (!goal.save_dir.empty()) confine_save_dir(save_root, goal.save_dir);
    return {};
  } catch (const std::exception& e) {
    return std::string("rejected: ") + e.what();
  }
}

std::string default_save_root() {
  const char* ros_home = std::getenv("ROS_HOME");
  const char* home = std::getenv("HOME");
  return (ros_home ? std::string(ros_home) : std::string(home ? home : ".") + "/.ros") +
         "/erfinv_captures";
}

CaptureReport empty_report() {
  CaptureReport r;
  r.success = false;
  r.mse_blurred = r.mse_restored_expected = r.mse_restored_executed = r.mse_restored_refined = NAN;
  r.psnr_blurred = r.psnr_restored_expected = r.psnr_restored_executed = r.psnr_restored_refined = NAN;
  r.psf_l1_executed_vs_planned = NAN;
  CapturePhaseTimes& ms = r.phase_ms;
  ms.plan = ms.positioning = ms.move = ms.move_after_exposure = ms.image = ms.estimate = ms.deblur =
      ms.publish = ms.compare = ms.save = ms.exposure_end_to_restored = ms.exposure_end_to_compare = NAN;
  return r;
}

void record_plan(const StageTrajectory& plan, CaptureReport& report) {
  report.trajectory_id = plan.trajectory_id;
  report.profile = plan.spec.profile;
  report.delta = plan.delta;
  report.t_final = plan.t_final;
  report.control_effort = plan.control_effort;
}

void record_evaluation(const CaptureEvaluation& e, CaptureReport& report) {
  report.mse_blurred = e.mse_blurred;
  report.psnr_blurred = e.psnr_blurred;
  for (const Restoration& r : e.restorations) {
    if (r.psf_source == "expected") {
      report.mse_restored_expected = r.mse;
      report.psnr_restored_expected = r.psnr;
    } else if (r.psf_source == "executed") {
      report.mse_restored_executed = r.mse;
      report.psnr_restored_executed = r.psnr;
    }
  }
  if (e.restorations.size() > 1) {
    report.mse_restored_refined = e.restorations.back().mse;
    report.psnr_restored_refined = e.restorations.back().psnr;
  }
}

std::vector<std::pair<std::string, double>> named_phase_times(const CapturePhaseTimes& ms) {
  return {{"plan", ms.plan},
          {"positioning", ms.positioning},
          {"move", ms.move},
          {"move_after_exposure", ms.move_after_exposure},
          {"image", ms.image},
          {"estimate", ms.estimate},
          {"deblur", ms.deblur},
          {"publish", ms.publish},
          {"compare", ms.compare},
          {"save", ms.save},
          {"exposure_end_to_restored", ms.exposure_end_to_restored},
          {"exposure_end_to_compare", ms.exposure_end_to_compare}};
}

}  // namespace erfinv_stage
