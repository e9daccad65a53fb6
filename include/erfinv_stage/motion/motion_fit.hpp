// The stage's executed motion, fitted to the commanded trajectory from tracked displacements.
//
// Model (x_c the commanded position, x_p the scale pivot = where the steps were counted from,
// normally the commanded start of the move):
//   x_e(t) = x_p + s * (x_c(t - L) - x_p) + J(t),   J(t) = sum_j a_j * [t >= t_j]
//   L   time offset: actuation and trigger latency (> 0: the stage is late);
//   s   scale: nominal / true steps_per_mm (a drive moving 2% too far has s = 1.02);
//   a_j position jumps (missed steps, a slip; < 0 when a +x move lost ground) at times t_j.
// Images see displacements only, d_i = x_e(t_i) - x_e(t_ref), so a free constant k is fitted
// too; the absolute position assumes no jump before the first sample.
// L is found by a grid scan and Brent's method (Boost.Math) on the least-squares cost, with
// (s, k, a_j) solved linearly for each L (Eigen QR): a variable-projection fit. Jumps are found
// greedily as the step that most reduces the residual, accepted when it is above the noise.
// Latency is only observable where the commanded speed changes (acceleration, the erfinv
// window), so frames should cover those parts of the move. Standard errors come from the
// Jacobian and the residual variance; a parameter the frames do not determine is held at its
// executed value and named; an F-test says whether the fit explains the frames better than the
// executed motion does (MotionFit::comparison).
#pragma once

#include <string>
#include <vector>

#include "erfinv_stage/core/trajectory.hpp"

namespace erfinv_stage {

// One tracked frame: its time on the commanded trajectory's time base and the stage
// displacement since the reference frame along +x, mm.
struct TrackedDisplacement {
  double t = 0;
  double d = 0;
};

struct MotionFitOptions {
  double max_latency = 0.1;      // s: L is searched in [-max_latency, max_latency]
  double latency_grid = 0.002;   // s: coarse scan step before Brent
  bool fit_scale = true;         // false: s = 1
  double scale_pivot = 0;        // mm, used when use_scale_pivot; else x_c(commanded.t_begin())
  bool use_scale_pivot = false;
  int max_jumps = 4;
  double min_jump = 0.002;       // mm: smaller steps are treated as noise
  double jump_threshold = 8.0;   // a jump must cut the cost by jump_threshold^2 sigma^2
  int min_samples = 8;
  // Observability (docs/MATH.md, "What the frames can determine"): a parameter whose standard
  // error exceeds its bound is held at its executed value (L = 0, s = 1) and named unobservable.
  double max_latency_stderr = 0.002;  // s
  double max_scale_stderr = 0.002;
  // Model comparison: the fitted model replaces the executed motion only when an F-test of the
  // two rejects the executed motion at this level.
  double significance = 1e-3;
};

struct PositionJump {
  double t = 0;     // s, midway between the samples it falls between
  double size = 0;  // mm
  double size_stderr = 0;  // mm
  double t_halfwidth = 0;  // s: it happened somewhere within t +- this (half the frame gap)
};

// The F-test of the fitted model against the executed motion (L = 0, s = 1, no jumps; only the
// displacement origin k free), on the same samples.
// The tracking errors are not white: a tracker's sub-pixel error depends on where the view is,
// and consecutive frames see nearly the same view (a slow pass, a dwell), so neighbouring
// residuals are alike. A smooth regressor's least-squares gain then carries (1 + rho) / (1 - rho)
// times the white-noise variance (rho the residuals' lag-1 autocorrelation), and the n frames
// hold only n_eff = n (1 - rho) / (1 + rho) independent ones (the AR(1) effective sample size).
// The test uses F / inflation on (extra, n_eff - 1 - extra) degrees of freedom; the white-noise
// F and p are kept for the report (docs/MATH.md).
struct ModelComparison {
  double sse_executed = 0, sse_fitted = 0;  // mm^2
  int extra_parameters = 0;                 // fitted beyond k (a jump counts 2: size and time)
  int dof = 0;                              // n_eff - parameters of the fitted model
  double residual_autocorrelation = 0;      // rho, lag 1, clamped to [0, 0.99]
  double effective_samples = 0;             // n_eff
  double f_statistic = 0;                   // corrected for rho
  double p_value = 1;                       // of the executed motion explaining the frames
  double f_white = 0, p_white = 1;          // as if the residuals were white
  bool supports_fit = false;                // p_value < significance
  std::string summary() const;              // "F(q, dof) = ..., p = ... (rho ..., white p ...)"
};

struct MotionFit {
  double latency = 0;  // L, s
  double scale = 1;    // s
  double offset = 0;   // k, mm (the displacement origin; not a stage property)
  double pivot = 0;    // x_p, mm
  std::vector<PositionJump> jumps;
  std::vector<double> t, residual;  // per sample (sorted by t), mm
  double residual_rms = 0;          // mm
  int samples_used = 0;
  double latency_stderr = 0, scale_stderr = 0;  // from the Jacobian (inf: undetermined)
  std::vector<std::string> unobservable;  // "latency", "scale": held at the executed value
  ModelComparison comparison;

  // x_e(t) per the fitted model (absolute, mm), without the residuals.
  double position(const Trajectory& commanded, double t) const;
  double jump_total(double t) const;  // J(t)
};

// `plan`: the commanded plan when `commanded` is the executed motion (its samples). Whether the
// frames determine a latency is judged on the plan's velocity: the samples' finite-difference
// velocity carries the steps' timing (+-1 step per sample), which no frame resolves and which
// made a constant-speed pass look determined (L anywhere in +-max_latency).
// Throws InvalidArgument for fewer than options.min_samples samples, non-finite samples, a
// non-positive max_latency or latency_grid.
MotionFit fit_motion(const Trajectory& commanded, std::vector<TrackedDisplacement> samples,
                     const MotionFitOptions& options = {}, const Trajectory* plan = nullptr);

}  // namespace erfinv_stage
