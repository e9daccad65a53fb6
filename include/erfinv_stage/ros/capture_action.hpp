// The Capture action's messages (erfinv_stage/Capture, CaptureReport) <-> the core: the
// Richardson-Lucy settings a goal asks for, and what a capture's plan and evaluation put in
// its report.
#pragma once

#include "erfinv_stage/deconvolution/restore.hpp"
#include "erfinv_stage/experiment/capture_evaluation.hpp"
#include "erfinv_stage/ros/messages.hpp"

namespace erfinv_stage {

// `defaults` (the coordinator's configuration) with the goal's settings: iterations 0,
// boundary "", damping 0 and accelerate false keep the defaults. Throws InvalidArgument naming
// the goal's bad value (an unknown boundary, iterations or damping out of bounds).
RestoreOptions restore_options(const CaptureGoal& goal, const RestoreOptions& defaults);

// A report with every quality figure NaN (unknown until measured) and success false.
CaptureReport empty_report();
// The plan's id, profile, delta, t_final and control effort.
void record_plan(const StageTrajectory& plan, CaptureReport& report);
// The blurred and restored figures: expected (the restoration named "expected"), executed (the
// one named "executed") and refined (the last one: the PSF used).
void record_evaluation(const CaptureEvaluation& evaluation, CaptureReport& report);

}  // namespace erfinv_stage
