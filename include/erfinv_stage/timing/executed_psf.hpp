// The PSF of the motion the driver actually played (docs/MATH.md, "Executed PSF"): the
// executed samples (motor count at each actual STEP edge, resampled on plan time) integrated
// over the actual trigger window, by the same psf_from_samples every PSF user calls, centred on
// the plan's x_eps. Beside it the planned PSF (psf_from_profile) and their L1 distance: how far
// the play strayed from the plan, in the units the deblur cares about.
#pragma once

#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "erfinv_stage/timing/executed_motion.hpp"

namespace erfinv_stage {

struct PsfGeometry {
  double px_per_mm = 8.0;  // the camera's magnification (planner's px_per_mm)
  double angle_deg = 0.0;  // scene motion direction in the image (planner's angle_deg)
  double max_l1 = 0.05;    // L1(executed, planned) above this flags the capture; 0..2
  // Throws InvalidArgument naming the setting and the bound.
  void validate() const;
};

struct ExecutedPsf {
  Psf executed;           // source Executed
  Psf planned;            // source Expected
  double l1 = 0;          // psf_l1_distance(executed, planned), 0..2
  bool exceeds = false;   // l1 > max_l1
};

// Throws InvalidArgument when the capture was not exposed, the plan has no profile, or the
// geometry is bad.
ExecutedPsf executed_psf(const CapturePlan& plan, const ExecutedCapture& executed,
                         const PsfGeometry& geometry);

}  // namespace erfinv_stage
