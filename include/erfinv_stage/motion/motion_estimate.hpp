// From a tracked frame sequence to the measured trajectory over the exposure and the refined
// PSF, with a verdict on whether they can be trusted.
//
// The measured trajectory is the commanded one warped by the fit (motion_fit.hpp: time offset,
// scale, position jumps) plus a smooth residual correction (the fit residuals, averaged over a
// few frames and interpolated in time), sampled densely over the exposure window. So between
// frames the trajectory has the commanded profile's shape, and what the model misses (a stall,
// resonance) still enters through the residuals. The PSF is psf_from_samples of it (source
// Measured), centred on the commanded x_eps so that a lost or gained position shows as a shift.
#pragma once

#include <string>
#include <vector>

#include "erfinv_stage/motion/image_to_stage.hpp"
#include "erfinv_stage/motion/motion_fit.hpp"
#include "erfinv_stage/core/exposure_window.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "erfinv_stage/core/trajectory.hpp"
#include "erfinv_stage/motion/translation_tracker.hpp"

namespace erfinv_stage {

enum class MotionStatus {
  Ok = 0,
  TooFewFrames,   // fewer tracked frames than min_frames (or in the window than min_in_window)
  Textureless,    // the reference cannot be tracked
  TrackingLost,   // too large a fraction of the frames was lost
  PoorFit,        // the motion model does not explain the frames (residual RMS too large)
  InvalidInput    // bad arguments (reported, not thrown, so a node can fall back)
};
std::string to_string(MotionStatus status);

// One frame of the stream: its time on the commanded trajectory's time base (s) and what the
// tracker made of it.
struct TrackedFrame {
  double t = 0;
  FrameTranslation translation;
};

struct MotionEstimateOptions {
  MotionFitOptions fit;
  int min_frames = 10;               // tracked frames over the whole sequence
  int min_frames_in_window = 4;      // tracked frames inside the exposure window
  double max_lost_fraction = 0.25;   // of the frames given
  double max_residual_rms = 0.05;    // mm: above it the model does not hold (PoorFit)
  bool residual_correction = true;
  int residual_smoothing = 3;        // frames averaged in the residual correction (odd)
  double output_dt = 0.0005;         // s: spacing of the measured trajectory's samples
  // The frames come from the camera that takes the long exposure (pulse_train): they share its
  // trigger-to-exposure latency, which the fit's L then includes. A second camera's frames do
  // not: the trigger latency is unobservable for it (named so in the estimate).
  bool frames_share_trigger = false;
};

struct MotionEstimate {
  MotionStatus status = MotionStatus::InvalidInput;
  std::string reason;  // empty when Ok
  MotionFit fit;       // valid when the fit ran (status Ok or PoorFit)
  bool fitted = false;
  std::vector<std::string> unobservable;  // the fit's held parameters (+ "trigger latency")
  // The measured trajectory over [exposure_begin, exposure_end] (absolute x, mm).
  std::vector<double> t, x;
  Psf psf;             // valid when status == Ok
  int frames = 0, frames_tracked = 0, frames_lost = 0, frames_in_window = 0;
  int reinitialisations = 0;
  double cross_track_rms_px = 0;  // content motion perpendicular to the stage axis
  bool ok() const { return status == MotionStatus::Ok; }
};

// Never throws for poor data: the status and reason say what is wrong. The frames' pixels are
// turned into mm with geometry.tracking; the measured PSF is at geometry.capture.
MotionEstimate estimate_motion(const std::vector<TrackedFrame>& frames, const Trajectory& commanded,
                               const ExposureWindow& window, const StreamGeometry& geometry,
                               const MotionEstimateOptions& options = {}, int reinitialisations = 0,
                               const Trajectory* plan = nullptr);  // fit_motion's plan

// The PSF to deblur with: the measured one when the estimate is Ok and the model comparison
// (MotionFit::comparison) supports the fit over the executed motion; else `baseline` (the
// executed PSF, or the expected one where there is none) flagged as a fallback with the reason:
// "consistent with executed motion (F..., p ...)" or why the estimate failed. Never a silently
// wrong PSF, and never a fit the frames do not support.
struct PsfChoice {
  Psf psf;
  bool fallback = false;
  std::string reason;
  std::vector<std::string> unobservable;  // the fit's held parameters
};
PsfChoice choose_psf(const MotionEstimate& estimate, const Psf& baseline);

}  // namespace erfinv_stage
