// The Capture action's messages (erfinv_stage/Capture, CaptureReport) <-> the core: the
// Richardson-Lucy settings a goal asks for, and what a capture's plan and evaluation put in
// its report.
#pragma once

#include "erfinv_stage/deconvolution/restore.hpp"
#include "erfinv_stage/experiment/capture_evaluation.hpp"
#include "erfinv_stage/ros/messages.hpp"

#include <string>
#include <utility>
#include <vector>

namespace erfinv_stage {

// `defaults` (the coordinator's configuration) with the goal's settings: iterations 0,
// boundary "", damping 0 and accelerate false keep the defaults. Throws InvalidArgument naming
// the goal's bad value (an unknown boundary, iterations or damping out of bounds).
RestoreOptions restore_options(const CaptureGoal& goal, const RestoreOptions& defaults);
// Why `goal` may not run, "" when it may: restore_options' bounds, and save_dir within
// save_root (experiment/save_dir.hpp). The coordinator rejects such a goal before it starts.
std::string capture_goal_problem(const CaptureGoal& goal, const RestoreOptions& defaults,
                                 const std::string& save_root);
// $ROS_HOME/erfinv_captures, ROS_HOME defaulting to ~/.ros as roscpp's own does.
std::string default_save_root();

// A report with every quality figure and phase time NaN (unknown until measured) and success false.
CaptureReport empty_report();
// The plan's id, profile, delta, t_final and control effort.
void record_plan(const StageTrajectory& plan, CaptureReport& report);
// The blurred and restored figures: expected (the restoration named "expected"), executed (the
// one named "executed") and refined (the last one: the PSF used).
void record_evaluation(const CaptureEvaluation& evaluation, CaptureReport& report);
// The report's phase times (ms) by name, in the order a capture runs them, ending with
// "exposure_end_to_restored" and "exposure_end_to_compare" (offsets from the exposure end): the
// one list behind erfinv_capture's table and report.json.
std::vector<std::pair<std::string, double>> named_phase_times(const CapturePhaseTimes& ms);

}  // namespace erfinv_stage
