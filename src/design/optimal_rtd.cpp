#include "erfinv_stage/design/optimal_rtd.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/profile_factory.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "knot_window.hpp"
#include "window_feasibility.hpp"

namespace erfinv_stage {
namespace {

// Margins that keep the planned profile inside the limits after the engine's rescaling.
constexpr double kMargin = 1e-7;
// Feasibility of an optimiser's answer: scaled constraint violation.
constexpr double kTolerance = 1e-8;

// Everything the callbacks need. Variables are scaled: z_0 = T / (tau / 2), z_{1+i} = v_i / v_e
// (i = 0 .. n-1) and, with a free entry, z_{n+1} = v_n / v_e (else v_n = v_e).
struct Problem {
  double tau, gamma, v_e, a, px_per_mm;
  bool free_entry;
  const RestorationErrorPredictor* predictor;
  mutable KnotWindow window;
  double entry_max = 0;  // mm/s, the fastest entry (v_e when it is fixed)
  double objective_step = 1e-6;  // forward-difference step of the objective
  mutable int evaluations = 0;

  unsigned dimension() const { return window.segments() + (free_entry ? 2 : 1); }
  std::vector<double> unscaled(const double* z) const {
    const int n = window.segments();
    std::vector<double> x(n + 2);
    x[0] = z[0] * tau / 2;
    for (int i = 1; i <= n; ++i) x[i] = z[i] * v_e;
    x[n + 1] = free_entry ? z[n + 1] * v_e : v_e;
    return x;
  }
  void set(const double* z) const { window.set(unscaled(z)); }
  double objective(const double* z) const {
    set(z);
    ++evaluations;
    const Psf psf = psf_from_residence_cdf([&](double y) { return window.cdf(y); }, gamma,
                                           px_per_mm, 0.0, PsfSource::Expected, CV_64F);
    return std::log(predictor->predict(psf.kernel).mse);
  }
  // Scaled so that 1 is the whole tau: 2 half_time / tau - 1 = 0.
  double duration(const double* z) const {
    set(z);
    return 2 * window.half_time() / tau - 1;
  }
  // Per segment: (v_{i+1}^2 - v_i^2) / (2 h a) - 1 <= 0 and -(...) - 1 <= 0; then c <= 0.999 gamma.
  void constraints(double* out, const double* z) const {
    set(z);
    const int n = window.segments();
    for (int i = 0; i < n; ++i) {
      const double r = window.acceleration(i) / a;
      out[2 * i] = r - 1;
      out[2 * i + 1] = -r - 1;
    }
    out[2 * n] = window.plateau() / gamma - 0.999;
  }
  int constraint_count() const { return 2 * window.segments() + 1; }
};

// Forward differences into grad (n values) around z (n values); f0 = f(z). `step` relative:
// 1e-6 for the closed-form model, 1e-4 when the border term (a float RL run) is in it.
template <class F>
void forward_gradient(F f, const double* z, unsigned n, double f0, double* grad, double step) {
  std::vector<double> zz(z, z + n);
  for (unsigned j = 0; j < n; ++j) {
    const double h = step * std::max(1.0, std::fabs(z[j]));
    zz[j] = z[j] + h;
    grad[j] = (f(zz.data()) - f0) / h;
    zz[j] = z[j];
  }
}

double objective_cb(unsigned n, const double* z, double* grad, void* data) {
  const auto* p = static_cast<const Problem*>(data);
  const double f = p->objective(z);
  if (grad)
    forward_gradient([&](const double* x) { return p->objective(x); }, z, n, f, grad,
                     p->objective_step);
  return f;
}

double duration_cb(unsigned n, const double* z, double* grad, void* data) {
  const auto* p = static_cast<const Problem*>(data);
  const double f = p->duration(z);
  if (grad) forward_gradient([&](const double* x) { return p->duration(x); }, z, n, f, grad, 1e-7);
  return f;
}

void constraints_cb(unsigned m, double* out, unsigned n, const double* z, double* grad,
                    void* data) {
  const auto* p = static_cast<const Problem*>(data);
  p->constraints(out, z);
  if (!grad) return;
  std::vector<double> zz(z, z + n), shifted(m);
  for (unsigned j = 0; j < n; ++j) {
    const double h = 1e-6 * std::max(1.0, std::fabs(z[j]));
    zz[j] = z[j] + h;
    p->constraints(shifted.data(), zz.data());
    for (unsigned i = 0; i < m; ++i) grad[i * n + j] = (shifted[i] - out[i]) / h;
    zz[j] = z[j];
  }
}

// The largest scaled violation of a point (0 when feasible).
double violation(const Problem& p, const std::vector<double>& z) {
  std::vector<double> c(p.constraint_count());
  p.constraints(c.data(), z.data());
  double worst = std::fabs(p.duration(z.data()));
  for (double v : c) worst = std::max(worst, v);
  return worst;
}

// Starts are built with n + 2 scaled values (the entry speed last); with a fixed entry the
// last is dropped (it is v_e).
std::vector<double> variables(const Problem& p, std::vector<double> z) {
  z.resize(p.dimension());
  return z;
}

// Speeds v_i = sqrt(v0^2 + (v_e^2 - v0^2) i / n): one constant acceleration from v_0 to v_e.
std::vector<double> ramp(const Problem& p, double v0, double crawl_time) {
  const int n = p.window.segments();
  std::vector<double> z(n + 2, 1.0);
  z[0] = crawl_time / (p.tau / 2);
  for (int i = 0; i < n; ++i)
    z[1 + i] = std::sqrt(v0 * v0 + (p.v_e * p.v_e - v0 * v0) * double(i) / n) / p.v_e;
  return z;
}

// A fixed profile's speeds at the knots, entered at its own entry speed (linear and parabolic
// have their own; the others follow v_e). A rest at x_eps (dwell, parabolic) becomes the
// crawl, lasting what the moving part leaves of tau. Empty when the profile does not exist
// here, or (free entry) its entry speed is outside [v_lo, entry_max].
std::vector<double> sampled(const Problem& p, const std::string& name, double v_lo) {
  ProfileSpec spec;
  spec.name = name;
  spec.tau = p.tau;
  spec.gamma = p.gamma;
  spec.entry_speed = p.v_e;
  std::shared_ptr<const ExposureProfile> profile;
  try {
    profile = make_profile(spec);
  } catch (const InvalidArgument&) {  // not at this entry speed
    return {};
  }
  const double entry = profile->entry_speed();
  if (p.free_entry ? !(entry >= v_lo && entry <= p.entry_max * (1 + 1e-12))
                   : std::fabs(entry - p.v_e) > 1e-9 * p.v_e)
    return {};
  const int n = p.window.segments();
  std::vector<double> z(n + 2, 0.0);
  for (int i = 0; i <= n; ++i) {
    const double v = 1.0 / profile->residence_density(p.gamma * double(i) / n);  // tau_r = 1 / v
    if (!std::isfinite(v)) return {};
    z[1 + i] = std::max(v, v_lo) / p.v_e;
  }
  z[n + 1] = std::min(entry, p.entry_max) / p.v_e;
  if (z[1] * p.v_e <= v_lo) {  // it rests: the crawl fills the window (duration rises with T)
    std::vector<double> x = variables(p, z);
    const auto d = [&](double t) { x[0] = t; return p.duration(x.data()); };
    double lo = 0, hi = 1;
    if (d(lo) < 0 && d(hi) > 0)
      for (int it = 0; it < 80; ++it) ((d(0.5 * (lo + hi)) < 0) ? lo : hi) = 0.5 * (lo + hi);
    z[0] = 0.5 * (lo + hi);
  }
  return z;
}

// Starting shapes, entered at v_e: a constant deceleration to the slowest allowed speed with a
// crawl filling tau (or to the speed that fills tau without one); a late stop at the
// acceleration bound (cruise at v_e, brake at a, crawl) when that fits; a box core (ramp at the
// bound to one constant speed). Then every fixed candidate that exists here (linear,
// parabolic, erfinv, parabolic_rtd, dwell) at its own speeds: those within the family (linear,
// parabolic, dwell: constant accelerations) are feasible points, so the optimum is never worse.
std::vector<std::vector<double>> starts(const Problem& p, double v_lo) {
  std::vector<std::vector<double>> out;
  const double half = p.tau / 2, g = p.gamma, v_e = p.v_e;
  const int n = p.window.segments();
  if (2 * g / (v_e + v_lo) <= half && v_e > v_lo) {
    // T + 2 (g - v_lo T) / (v_e + v_lo) = half.
    const double t = (half - 2 * g / (v_e + v_lo)) * (v_e + v_lo) / (v_e - v_lo);
    out.push_back(ramp(p, v_lo, std::min(t, 0.99 * g / v_lo)));
  } else {
    out.push_back(ramp(p, std::max(v_lo, 4 * g / p.tau - v_e), 0.0));
  }
  const double brake = (v_e * v_e - v_lo * v_lo) / (2 * p.a);
  const double moving = (g - brake) / v_e + (v_e - v_lo) / p.a;
  if (brake < g && moving < half) {
    std::vector<double> z(n + 2, 1.0);
    z[0] = (half - moving) / half;
    const double c = v_lo * (half - moving);
    for (int i = 0; i < n; ++i) {
      const double y = c + (g - c) * double(i) / n;
      z[1 + i] = std::sqrt(std::min(v_e * v_e, v_lo * v_lo + 2 * p.a * (y - c))) / v_e;
    }
    out.push_back(z);
  }
  // A box core: change speed at the bound from v_e to the one constant speed v_c that fills
  // tau with the rest of the window (the shape v_min asks for, and linear's at small v_e).
  const auto half_time = [&](double vc) {
    const double d = std::fabs(v_e * v_e - vc * vc) / (2 * p.a);
    return d >= g ? NAN : std::fabs(v_e - vc) / p.a + (g - d) / vc;
  };
  double lo = v_lo, hi = v_e;  // half_time falls as v_c rises: bracket half
  while (!(half_time(hi) < half) && hi < 1e3 * v_e) hi *= 1.5;
  if (half_time(lo) > half && half_time(hi) < half) {
    for (int k = 0; k < 100; ++k) ((half_time(0.5 * (lo + hi)) > half) ? lo : hi) = 0.5 * (lo + hi);
    const double vc = hi, d = std::fabs(v_e * v_e - vc * vc) / (2 * p.a);
    std::vector<double> z(n + 2, vc / v_e);
    z[0] = 0;
    z[n + 1] = 1;
    for (int i = 0; i < n; ++i) {
      const double y = g * double(i) / n, into = y - (g - d);  // distance into the ramp
      if (into > 0) z[1 + i] = std::sqrt(vc * vc + (v_e * v_e - vc * vc) * into / d) / v_e;
    }
    out.push_back(z);
  }
  for (const char* name : {"linear", "parabolic", "erfinv", "parabolic_rtd", "dwell"}) {
    std::vector<double> z = sampled(p, name, v_lo);
    if (!z.empty()) out.push_back(z);
  }
  return out;
}

// Scales a start's free speeds (within their bounds) so that the window lasts tau, when a
// factor in [1/4, 4] does: a start that is feasible then competes as it is.
void fit_duration(const Problem& p, std::vector<double>& z, const std::vector<double>& lower,
                  const std::vector<double>& upper) {
  const auto scaled = [&](double k) {
    std::vector<double> x = z;
    for (std::size_t i = 1; i < x.size(); ++i) x[i] = std::clamp(z[i] * k, lower[i], upper[i]);
    return x;
  };
  const auto d = [&](double k) { return p.duration(scaled(k).data()); };  // falls as k rises
  double lo = 0.25, hi = 4;
  if (!(d(lo) >= 0 && d(hi) <= 0)) return;
  for (int it = 0; it < 80; ++it) ((d(0.5 * (lo + hi)) > 0) ? lo : hi) = 0.5 * (lo + hi);
  z = scaled(0.5 * (lo + hi));
}

std::string active_limits(const Problem& p, const StageLimits& l, double v_lo) {
  std::vector<std::string> names;
  const KnotWindow& w = p.window;
  bool accel = false, at_v_min = false, at_v_max = false;
  for (int i = 0; i < w.segments(); ++i) accel |= std::fabs(w.acceleration(i)) > p.a * (1 - 1e-3);
  for (int i = 0; i <= w.segments(); ++i) {
    at_v_min |= l.v_min > 0 && w.speed(i) < v_lo * (1 + 1e-3);
    at_v_max |= l.v_max > 0 && w.speed(i) > l.v_max * (1 - 1e-3);
  }
  if (accel) names.push_back(l.a_max > 0 ? "a_max" : "acceleration bound");
  if (at_v_min) names.push_back("v_min");
  if (at_v_max) names.push_back("v_max");
  if (l.v_min <= 0 && w.crawl_time() > 1e-6 && w.speed(0) < v_lo * (1 + 1e-3))
    names.push_back("rest at x_eps");
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s.empty() ? "none" : s;
}

}  // namespace

OptimalRtd design_optimal_rtd(const OptimalRtdRequest& req) {
  const ProfileSpec& spec = req.capture.profile;
  const double tau = spec.tau, gamma = spec.gamma, v_e = spec.entry_speed;
  require_positive("tau", tau);
  require_positive("gamma", gamma);
  require_positive("px_per_mm", req.px_per_mm);
  require_non_negative("t_final_max", req.t_final_max);
  require_in_range("segments", req.segments, 0, 400);
  const StageLimits& lim = req.capture.limits;
  require_non_negative("v_min", lim.v_min);
  require_non_negative("v_max", lim.v_max);
  require_non_negative("a_max", lim.a_max);
  // The crawl that stands for a rest covers 1 % of a pixel over the whole exposure.
  const double crawl = 0.01 / (req.px_per_mm * tau);
  require_feasible_window(tau, gamma, v_e, lim, crawl);
  const RestorationErrorPredictor predictor(req.model);

  const int n = req.segments > 0
                    ? req.segments
                    : std::clamp(static_cast<int>(std::ceil(gamma * req.px_per_mm)), 12, 40);
  const double a = window_acceleration_bound(lim, tau, gamma, v_e) * (1 - kMargin);
  const double v_lo = std::max(lim.v_min * (1 + kMargin), crawl);
  const double v_hi = lim.v_max > 0 ? lim.v_max * (1 - kMargin) : HUGE_VAL;
  Problem p{tau, gamma, v_e, a, req.px_per_mm, req.free_entry, &predictor, KnotWindow(gamma, n)};
  if (req.model.boundary != RlBoundary::Symmetric) p.objective_step = 1e-4;

  // The speeds within [v_lo, v_hi]; a free entry speed within [v_lo, v_up]: up to v_e, or up to
  // parabolic's 4 gamma / tau, the stop-and-go speed it flies whatever v_e (linear's 2 gamma /
  // tau is below it), so that the optimum is never worse than either.
  const unsigned dim = p.dimension();
  std::vector<double> lower(dim, v_lo / v_e), upper(dim, v_hi / v_e);
  lower[0] = 0;
  upper[0] = 1;
  if (req.free_entry) upper[n + 1] = std::min(std::max(v_e, 4 * gamma / tau), v_hi) / v_e;
  p.entry_max = req.free_entry ? upper[n + 1] * v_e : v_e;

  std::vector<double> best;
  double best_f = std::numeric_limits<double>::infinity();
  std::vector<std::vector<double>> points = starts(p, v_lo);
  // Every start, then once more from the best point reached (SLSQP stops early on a rough
  // objective: the PSF is pixel-sampled).
  for (std::size_t k = 0; k <= points.size(); ++k) {
    if (k == points.size() && best.empty()) break;
    std::vector<double> z = k < points.size() ? variables(p, points[k]) : best;
    for (unsigned i = 0; i < dim; ++i) z[i] = std::clamp(z[i], lower[i], upper[i]);
    fit_duration(p, z, lower, upper);
    nlopt::opt opt(nlopt::LD_SLSQP, dim);
    opt.set_lower_bounds(lower);
    opt.set_upper_bounds(upper);
    opt.set_min_objective(objective_cb, &p);
    opt.add_equality_constraint(duration_cb, &p, 1e-12);
    opt.add_inequality_mconstraint(constraints_cb, &p,
                                   std::vector<double>(p.constraint_count(), 1e-12));
    opt.set_xtol_rel(1e-8);
    opt.set_ftol_abs(1e-9);
    opt.set_maxeval(500);
    // A start that is feasible already competes even when SLSQP gives up on it (a
    // degenerate feasible set: dwell at exactly its acceleration is a single point).
    const std::vector<double> start = z;
    double f = 0;
    try {
      opt.optimize(z, f);
    } catch (const nlopt::roundoff_limited&) {  // the point reached is still usable
    } catch (const std::runtime_error&) {       // failed: only the start may be kept
      z = start;
    }
    for (const auto& point : {z, start}) {
      f = p.objective(point.data());
      if (violation(p, point) <= kTolerance && f < best_f) best_f = f, best = point;
    }
  }
  if (best.empty())
    throw InvalidArgument("entry_speed", v_e,
                          "the RTD optimiser found no window within the limits at this entry "
                          "speed (a_max " + number(lim.a_max) + ", v_min " + number(lim.v_min) +
                              ", v_max " + number(lim.v_max) + ")");

  p.set(best.data());
  OptimalRtd out;
  out.spec = p.window.spec(tau);
  out.acceleration_bound = window_acceleration_bound(lim, tau, gamma, v_e);
  out.active = active_limits(p, lim, v_lo);
  out.entry_speed = p.window.speed(n);
  out.evaluations = p.evaluations;
  CaptureRequest planned = req.capture;
  planned.profile = out.spec;
  out.plan = plan_capture(planned);
  if (req.t_final_max > 0 && out.plan.t_final > req.t_final_max)
    throw InvalidArgument("t_final", out.plan.t_final,
                          "exceeds t_final_max = " + number(req.t_final_max) + " s (the move at "
                          "entry speed " + number(out.entry_speed) +
                              " mm/s; a faster entry shortens it)",
                          req.t_final_max);
  out.predicted = predictor.predict(psf_from_profile(*out.plan.profile, req.px_per_mm).kernel);
  return out;
}

}  // namespace erfinv_stage
