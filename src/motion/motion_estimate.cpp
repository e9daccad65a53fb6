#include "erfinv_stage/motion/motion_estimate.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/psf_distance.hpp"

namespace erfinv_stage {

std::string to_string(MotionStatus status) {
  switch (status) {
    case MotionStatus::Ok: return "ok";
    case MotionStatus::TooFewFrames: return "too_few_frames";
    case MotionStatus::Textureless: return "textureless";
    case MotionStatus::TrackingLost: return "tracking_lost";
    case MotionStatus::PoorFit: return "poor_fit";
    case MotionStatus::InvalidInput: return "invalid_input";
  }
  return "unknown";
}

namespace {

// Residuals averaged over `width` neighbouring frames, then joined linearly in time and held
// constant beyond the first and last frame.
class ResidualCorrection {
 public:
  ResidualCorrection(const std::vector<double>& t, const std::vector<double>& r, int width)
      : t_(t), r_(r.size()) {
    const int n = static_cast<int>(r.size()), h = std::max(0, width / 2);
    for (int i = 0; i < n; ++i) {
      const int a = std::max(0, i - h), b = std::min(n - 1, i + h);
      double s = 0;
      for (int j = a; j <= b; ++j) s += r[j];
      r_[i] = s / (b - a + 1);
    }
  }
  double operator()(double time) const {
    if (t_.empty()) return 0.0;
    if (time <= t_.front()) return r_.front();
    if (time >= t_.back()) return r_.back();
    const size_t k = std::upper_bound(t_.begin(), t_.end(), time) - t_.begin();
    const double w = (time - t_[k - 1]) / (t_[k] - t_[k - 1]);
    return (1 - w) * r_[k - 1] + w * r_[k];
  }

 private:
  std::vector<double> t_, r_;
};

MotionEstimate fail(MotionEstimate e, MotionStatus s, const std::string& reason) {
  e.status = s;
  e.reason = reason;
  return e;
}

}  // namespace

MotionEstimate estimate_motion(const std::vector<TrackedFrame>& frames, const Trajectory& commanded,
                               const ExposureWindow& window, const StreamGeometry& geometry,
                               const MotionEstimateOptions& options, int reinitialisations,
                               const Trajectory* plan) {
  MotionEstimate e;
  e.frames = static_cast<int>(frames.size());
  e.reinitialisations = reinitialisations;
  try {
    geometry.validate();
    require_finite("exposure.start", window.start);
    require_finite("exposure.end", window.end);
    require_finite("exposure.x_eps", window.x_eps);
    if (!(window.end > window.start))
      throw InvalidArgument("exposure.end", window.end,
                            "must be > exposure.begin = " + number(window.start) + " s");
    require_positive("output_dt", options.output_dt);
    require_in_range("max_lost_fraction", options.max_lost_fraction, 0.0, 1.0);
    require_positive("max_residual_rms", options.max_residual_rms);
    if (commanded.segments().empty())
      throw InvalidArgument("commanded.segments", 0, "no commanded trajectory");
  } catch (const std::exception& ex) {
    return fail(e, MotionStatus::InvalidInput, ex.what());
  }

  std::vector<TrackedDisplacement> samples;
  double cross = 0;
  std::string last_loss;
  for (const TrackedFrame& f : frames) {
    if (!f.translation.ok || !std::isfinite(f.t)) {
      ++e.frames_lost;
      last_loss = f.translation.reason;
      continue;
    }
    samples.push_back({f.t, geometry.tracking.along_track_mm(f.translation.dx, f.translation.dy)});
    const double c = geometry.tracking.cross_track_px(f.translation.dx, f.translation.dy);
    cross += c * c;
    if (f.t >= window.start && f.t <= window.end) ++e.frames_in_window;
  }
  e.frames_tracked = static_cast<int>(samples.size());
  if (e.frames_tracked) e.cross_track_rms_px = std::sqrt(cross / e.frames_tracked);

  std::ostringstream why;
  if (e.frames > 0 && e.frames_lost > options.max_lost_fraction * e.frames) {
    why << "tracking lost in " << e.frames_lost << " of " << e.frames << " frames (> "
        << options.max_lost_fraction * 100 << "%); last: " << last_loss;
    return fail(e, MotionStatus::TrackingLost, why.str());
  }
  const int min_frames = std::max(options.min_frames, options.fit.min_samples);
  if (e.frames_tracked < min_frames) {
    why << "too few frames: " << e.frames_tracked << " tracked of " << e.frames
        << " received, need >= " << min_frames;
    return fail(e, MotionStatus::TooFewFrames, why.str());
  }
  if (e.frames_in_window < options.min_frames_in_window) {
    why << "too few frames in the exposure window [" << window.start << ", " << window.end
        << "] s: " << e.frames_in_window << ", need >= " << options.min_frames_in_window;
    return fail(e, MotionStatus::TooFewFrames, why.str());
  }

  // No frame inside the exposure (pulse_train): a scale error and a position jump somewhere in
  // the gap both only offset the exit against the approach, and the jump's time inside the
  // exposure, which is what the PSF depends on, cannot be seen at all. Both are held (seen on the
  // mock: a free scale absorbed 10 lost steps and made the restoration 35x worse).
  MotionFitOptions fit_options = options.fit;
  std::vector<std::string> blind;
  if (e.frames_in_window == 0) {
    if (fit_options.fit_scale) blind.push_back("scale");
    if (fit_options.max_jumps > 0) blind.push_back("jumps");
    fit_options.fit_scale = false;
    fit_options.max_jumps = 0;
  }
  try {
    e.fit = fit_motion(commanded, samples, fit_options, plan);
  } catch (const std::exception& ex) {
    return fail(e, MotionStatus::InvalidInput, std::string("motion fit: ") + ex.what());
  }
  e.fitted = true;
  e.unobservable = e.fit.unobservable;
  e.unobservable.insert(e.unobservable.end(), blind.begin(), blind.end());
  if (!options.frames_share_trigger) e.unobservable.push_back("trigger latency");

  // The measured trajectory, densely over the window (jump instants kept as sample times).
  const ResidualCorrection correction(e.fit.t, e.fit.residual,
                                      options.residual_correction ? options.residual_smoothing : 0);
  const int n = std::max(2, static_cast<int>(std::ceil((window.end - window.start) /
                                                       options.output_dt)) + 1);
  for (int i = 0; i < n; ++i) {
    const double t = i + 1 == n ? window.end
                                : window.start + (window.end - window.start) * i / (n - 1);
    e.t.push_back(t);
    e.x.push_back(e.fit.position(commanded, t) +
                  (options.residual_correction ? correction(t) : 0.0));
  }

  if (e.fit.residual_rms > options.max_residual_rms) {
    why << "poor fit: residual RMS " << e.fit.residual_rms << " mm > max_residual_rms "
        << options.max_residual_rms << " mm over " << e.fit.samples_used << " frames";
    return fail(e, MotionStatus::PoorFit, why.str());
  }
  try {
    e.psf = psf_from_samples(e.t, e.x, window.start, window.end, window.x_eps,
                             geometry.capture.px_per_mm, geometry.capture.angle_deg, PsfSource::Measured);
  } catch (const std::exception& ex) {
    return fail(e, MotionStatus::InvalidInput, std::string("measured PSF: ") + ex.what());
  }
  e.status = MotionStatus::Ok;
  return e;
}

namespace {
// The measured PSF must also differ from the baseline by at least this L1: the F-test assumes
// white tracking noise, and a tracker's small systematic errors make it reject the executed
// motion for fits that change nothing the deblur could use (seen: a spurious jump on a dwell
// with no fault, 1.029 x the planned MSE).
constexpr double kMinPsfChange = 0.02;
}  // namespace

PsfChoice choose_psf(const MotionEstimate& estimate, const Psf& baseline) {
  const double min_change = kMinPsfChange;
  PsfChoice c;
  c.unobservable = estimate.unobservable;
  const std::string held =
      c.unobservable.empty() ? "" : "; unobservable, held at the executed value: " + [&] {
        std::string s;
        for (const std::string& u : c.unobservable) s += (s.empty() ? "" : ", ") + u;
        return s;
      }();
  const double change = estimate.ok() && !estimate.psf.kernel.empty() && !baseline.kernel.empty()
                            ? psf_l1_distance(estimate.psf.kernel, baseline.kernel)
                            : 0.0;
  if (estimate.ok() && estimate.fit.comparison.supports_fit && change >= min_change) {
    c.psf = estimate.psf;
    c.reason = "the fit explains the frames better than the executed motion (" +
               estimate.fit.comparison.summary() + ", L1 to it " + number(change) + ")" + held;
    return c;
  }
  c.psf = baseline;
  c.fallback = true;
  if (estimate.ok())
    c.reason = "consistent with executed motion (" + estimate.fit.comparison.summary() +
               ", L1 to it " + number(change) + " vs min " + number(min_change) + ")" + held;
  else
    c.reason = to_string(estimate.status) + ": " +
               (estimate.reason.empty() ? "no measured PSF" : estimate.reason) + held;
  return c;
}

}  // namespace erfinv_stage
