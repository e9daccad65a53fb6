// The capture coordinator's action feedback: the phase a capture is in and the fraction of the
// whole capture done. Each phase owns a fixed share of [0, 1] in the order a capture runs them;
// only the move's share is subdivided, in proportion to the move's own fraction done (what the
// stage driver reports), so the fraction never goes back within a capture.
//   planning 0 | positioning 0.02 | moving, exposing 0.05 .. 0.60 (the move) |
//   exposing 0.62 (after the move: the image) | estimating 0.70 | deblurring 0.80 (the PSF used;
//   ~restored at its end) | comparing 0.90 (the other PSFs' restorations) | done 1
#pragma once

#include <string>

namespace erfinv_stage {

enum class CapturePhase { Planning, Positioning, Moving, Exposing, Estimating, Deblurring, Comparing, Done };
// The action's phase names: "planning", "positioning", "moving", "exposing", ...
std::string to_string(CapturePhase phase);

struct CaptureProgress {
  CapturePhase phase = CapturePhase::Planning;
  double fraction = 0;  // of the whole capture, 0 .. 1
};

// At the start of `phase`; Moving and Exposing give the move's start and the image wait.
CaptureProgress capture_progress(CapturePhase phase);
// During the move: `move_fraction` of the move done (clamped to [0, 1]; NaN counts as 0) and
// whether the exposure is running (phase Exposing, else Moving).
CaptureProgress move_progress(double move_fraction, bool exposing);

}  // namespace erfinv_stage
