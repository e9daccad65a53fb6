// The motion estimator's /diagnostics for its last estimate: what was tracked, the fit's
// parameters and the model comparison, and a summary (OK: measured PSF or consistent with the
// executed motion; WARN: the refinement could not run, with its reason).
#pragma once

#include <diagnostic_updater/DiagnosticStatusWrapper.h>

#include "erfinv_stage/motion/motion_estimate.hpp"

namespace erfinv_stage {

void add_motion_estimate_diagnostics(diagnostic_updater::DiagnosticStatusWrapper& st,
                                     const MotionEstimate& e);

}  // namespace erfinv_stage
