#include "erfinv_stage/motion/motion_fit.hpp"

#include <Eigen/Dense>
#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/tools/minima.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

namespace {

struct LinearSolution {
  double sse = std::numeric_limits<double>::infinity();
  Eigen::VectorXd coef;  // [s (if fitted), k, a_1..a_m]
  Eigen::VectorXd residual;
};

class Problem {
 public:
  Problem(const Trajectory& commanded, const std::vector<TrackedDisplacement>& s,
          const MotionFitOptions& o, double pivot, bool hold_latency)
      : cmd_(commanded), samples_(s), options_(o), pivot_(pivot), hold_latency_(hold_latency) {}

  // Jumps are given as the index of the first sample after them.
  LinearSolution solve(double latency, const std::vector<int>& jumps) const {
    const int n = static_cast<int>(samples_.size());
    const int scale_cols = options_.fit_scale ? 1 : 0;
    Eigen::MatrixXd A(n, scale_cols + 1 + static_cast<int>(jumps.size()));
    Eigen::VectorXd b(n);
    for (int i = 0; i < n; ++i) {
      const double c = cmd_.state(samples_[i].t - latency).x - pivot_;
      b(i) = samples_[i].d;
      if (scale_cols) A(i, 0) = c;
      else b(i) -= c;
      A(i, scale_cols) = 1.0;
      for (size_t j = 0; j < jumps.size(); ++j)
        A(i, scale_cols + 1 + static_cast<int>(j)) = i >= jumps[j] ? 1.0 : 0.0;
    }
    LinearSolution out;
    out.coef = A.colPivHouseholderQr().solve(b);
    out.residual = b - A * out.coef;
    out.sse = out.residual.squaredNorm();
    return out;
  }

  double best_latency(const std::vector<int>& jumps) const {
    if (hold_latency_) return 0.0;  // held at the executed value
    const double lmax = options_.max_latency, step = options_.latency_grid;
    double best = 0, best_sse = std::numeric_limits<double>::infinity();
    for (double l = -lmax; l <= lmax + 1e-12; l += step) {
      const double sse = solve(l, jumps).sse;
      if (sse < best_sse) {
        best_sse = sse;
        best = l;
      }
    }
    const auto r = boost::math::tools::brent_find_minima(
        [&](double l) { return solve(l, jumps).sse; }, std::max(-lmax, best - step),
        std::min(lmax, best + step), 40);
    return r.second <= best_sse ? r.first : best;
  }

 private:
  const Trajectory& cmd_;
  const std::vector<TrackedDisplacement>& samples_;
  const MotionFitOptions& options_;
  double pivot_;
  bool hold_latency_;
};

// Lag-1 autocorrelation of residuals in time order, clamped to [0, 0.99] (ModelComparison).
double lag1_autocorrelation(const double* r, std::size_t n) {
  double lag1 = 0, energy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    energy += r[i] * r[i];
    if (i > 0) lag1 += r[i] * r[i - 1];
  }
  return energy > 0 ? std::clamp(lag1 / energy, 0.0, 0.99) : 0.0;
}

// How much more a smooth regressor picks up from AR(1) noise of that autocorrelation than from
// white noise of the same variance.
double correlation_inflation(double rho) { return (1 + rho) / (1 - rho); }

}  // namespace

double MotionFit::jump_total(double time) const {
  double j = 0;
  for (const PositionJump& p : jumps)
    if (time >= p.t) j += p.size;
  return j;
}

double MotionFit::position(const Trajectory& commanded, double time) const {
  return pivot + scale * (commanded.state(time - latency).x - pivot) + jump_total(time);
}

namespace {

// One fit with latency and scale free or held (options.fit_scale false: s held at 1).
MotionFit fit_once(const Trajectory& commanded, const Trajectory& velocity,
                   const std::vector<TrackedDisplacement>& samples, const MotionFitOptions& options,
                   double pivot, bool hold_latency) {
  MotionFit fit;
  fit.pivot = pivot;
  const Problem problem(commanded, samples, options, fit.pivot, hold_latency);
  const int n = static_cast<int>(samples.size());
  const int scale_cols = options.fit_scale ? 1 : 0;
  std::vector<int> jumps;
  double latency = problem.best_latency(jumps);
  LinearSolution sol = problem.solve(latency, jumps);
  while (static_cast<int>(jumps.size()) < options.max_jumps) {
    // The step that best explains the residual: for a step regressor orthogonal to the
    // constant, the cost drops by S_b^2 n / (b (n - b)), S_b the residual sum after b.
    const Eigen::VectorXd& r = sol.residual;
    double tail = r.sum(), best_gain = 0;
    int best_b = -1;
    for (int b = 1; b < n; ++b) {
      tail -= r(b - 1);
      if (std::find(jumps.begin(), jumps.end(), b) != jumps.end()) continue;
      const double gain = tail * tail * n / (static_cast<double>(b) * (n - b));
      if (gain > best_gain) {
        best_gain = gain;
        best_b = b;
      }
    }
    if (best_b < 0) break;
    std::vector<int> trial = jumps;
    trial.push_back(best_b);
    std::sort(trial.begin(), trial.end());
    const double trial_latency = problem.best_latency(trial);
    const LinearSolution trial_sol = problem.solve(trial_latency, trial);
    const int dof = n - static_cast<int>(trial_sol.coef.size()) - 1;
    if (dof < 1) break;
    // The noise a step must stand out of: correlated tracking errors look like steps too.
    const double inflation = correlation_inflation(
        lag1_autocorrelation(trial_sol.residual.data(), static_cast<std::size_t>(trial_sol.residual.size())));
    const double sigma2 = std::max(trial_sol.sse / dof, 1e-30) * inflation;
    const int col = scale_cols + 1 +
                    static_cast<int>(std::find(trial.begin(), trial.end(), best_b) - trial.begin());
    const double size = trial_sol.coef(col);
    if (std::abs(size) < options.min_jump ||
        sol.sse - trial_sol.sse < options.jump_threshold * options.jump_threshold * sigma2)
      break;
    jumps = trial;
    latency = trial_latency;
    sol = trial_sol;
  }

  fit.latency = latency;
  fit.scale = options.fit_scale ? sol.coef(0) : 1.0;
  fit.offset = sol.coef(scale_cols);
  for (size_t j = 0; j < jumps.size(); ++j) {
    const int b = jumps[j];
    fit.jumps.push_back({0.5 * (samples[b - 1].t + samples[b].t),
                         sol.coef(scale_cols + 1 + static_cast<int>(j)), 0.0,
                         0.5 * (samples[b].t - samples[b - 1].t)});
  }
  fit.samples_used = n;
  for (int i = 0; i < n; ++i) {
    fit.t.push_back(samples[i].t);
    fit.residual.push_back(sol.residual(i));
  }
  fit.residual_rms = std::sqrt(sol.sse / n);

  // Standard errors from the Jacobian in (L, s, k, a_j): d/dL = -s v_c(t - L), d/ds = x_c - x_p
  // (v_c: the plan's when the model is the executed samples, fit_motion).
  const int lat_cols = hold_latency ? 0 : 1;
  const int p = static_cast<int>(sol.coef.size()) + lat_cols;
  fit.latency_stderr = fit.scale_stderr = std::numeric_limits<double>::infinity();
  if (hold_latency) fit.latency_stderr = 0;
  if (!options.fit_scale) fit.scale_stderr = 0;
  if (n > p) {
    Eigen::MatrixXd J(n, p);
    for (int i = 0; i < n; ++i) {
      const TrajectoryState c = commanded.state(samples[i].t - latency);
      int col = 0;
      if (lat_cols) J(i, col++) = -fit.scale * velocity.state(samples[i].t - latency).v;
      if (scale_cols) J(i, col++) = c.x - fit.pivot;
      J(i, col++) = 1.0;
      for (int b : jumps) J(i, col++) = i >= b ? 1.0 : 0.0;
    }
    const double sigma2 = sol.sse / (n - p);
    // Column-scaled so that a badly scaled but determined parameter is not called singular.
    const Eigen::VectorXd norms = J.colwise().norm().cwiseMax(1e-300);
    const Eigen::MatrixXd Js = J * norms.cwiseInverse().asDiagonal();
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Js, Eigen::ComputeThinV);
    const Eigen::VectorXd sv = svd.singularValues();
    if (sv.size() == p && sv(p - 1) > 1e-9 * sv(0)) {
      const Eigen::MatrixXd V = svd.matrixV();
      const Eigen::MatrixXd cov_s = V * sv.cwiseInverse().cwiseAbs2().asDiagonal() * V.transpose();
      const auto se = [&](int k) { return std::sqrt(std::max(0.0, cov_s(k, k) * sigma2)) / norms(k); };
      int col = 0;
      if (lat_cols) fit.latency_stderr = se(col++);
      if (scale_cols) fit.scale_stderr = se(col++);
      ++col;  // k
      for (PositionJump& jump : fit.jumps) jump.size_stderr = se(col++);
    } else {
      for (PositionJump& jump : fit.jumps) jump.size_stderr = std::numeric_limits<double>::infinity();
    }
  }
  return fit;
}

// The F-test of `fit` against the executed motion on the same samples.
ModelComparison compare_to_executed(const Trajectory& commanded,
                                    const std::vector<TrackedDisplacement>& samples,
                                    const MotionFit& fit, const MotionFitOptions& options,
                                    bool latency_free) {
  ModelComparison c;
  const int n = static_cast<int>(samples.size());
  double mean = 0;
  std::vector<double> r(n);
  for (int i = 0; i < n; ++i) {
    r[i] = samples[i].d - commanded.state(samples[i].t).x;
    mean += r[i];
  }
  mean /= n;
  for (int i = 0; i < n; ++i) c.sse_executed += (r[i] - mean) * (r[i] - mean);
  for (const double e : fit.residual) c.sse_fitted += e * e;
  c.extra_parameters = (latency_free ? 1 : 0) + (options.fit_scale ? 1 : 0) +
                       2 * static_cast<int>(fit.jumps.size());
  const int q = c.extra_parameters;
  const int dof_white = n - 1 - q;
  c.effective_samples = n;
  c.dof = dof_white;
  if (q == 0 || dof_white < 1) return c;
  // Lag-1 autocorrelation of the fitted residuals (in time order), and what it does to n.
  c.residual_autocorrelation = lag1_autocorrelation(fit.residual.data(), fit.residual.size());
  const double inflation = correlation_inflation(c.residual_autocorrelation);
  c.effective_samples = n / inflation;
  const double gain = std::max(0.0, c.sse_executed - c.sse_fitted) / q;
  // No tracker resolves better than ~0.1 um: noise-free data must not make any gain "significant".
  constexpr double kNoiseFloorMm = 1e-4;
  const double noise = std::max(c.sse_fitted / dof_white, kNoiseFloorMm * kNoiseFloorMm);
  const auto p_of = [q](double f, double dof) {
    if (!std::isfinite(f)) return 0.0;
    return boost::math::cdf(boost::math::complement(boost::math::fisher_f(q, dof), f));
  };
  c.f_white = gain / noise;
  c.p_white = p_of(c.f_white, dof_white);
  // Fewer independent frames than the test needs: the frames cannot reject the executed motion.
  const double dof_eff = c.effective_samples - 1 - q;
  c.dof = std::max(0, static_cast<int>(std::floor(dof_eff)));
  if (dof_eff < 1) return c;
  c.f_statistic = c.f_white / inflation;
  c.p_value = p_of(c.f_statistic, dof_eff);
  c.supports_fit = c.p_value < options.significance;
  return c;
}

}  // namespace

std::string ModelComparison::summary() const {
  std::ostringstream s;
  s << "F(" << extra_parameters << ", " << dof << ") = " << f_statistic << ", p = " << p_value
    << "; residual autocorrelation " << residual_autocorrelation << ", " << effective_samples
    << " effective frames; white-noise F " << f_white << ", p " << p_white;
  return s.str();
}

MotionFit fit_motion(const Trajectory& commanded, std::vector<TrackedDisplacement> samples,
                     const MotionFitOptions& options, const Trajectory* plan) {
  require_positive("motion_fit.max_latency", options.max_latency);
  require_positive("motion_fit.latency_grid", options.latency_grid);
  require_at_least("motion_fit.min_samples", options.min_samples, 3);
  require_non_negative("motion_fit.min_jump", options.min_jump);
  require_non_negative("motion_fit.jump_threshold", options.jump_threshold);
  require_positive("motion_fit.max_latency_stderr", options.max_latency_stderr);
  require_positive("motion_fit.max_scale_stderr", options.max_scale_stderr);
  require_in_range("motion_fit.significance", options.significance, 1e-12, 0.5);
  if (commanded.segments().empty())
    throw InvalidArgument("commanded.segments", 0.0, "a commanded trajectory must not be empty");
  if (static_cast<int>(samples.size()) < options.min_samples)
    throw InvalidArgument("motion_fit.samples", static_cast<double>(samples.size()),
                          "needs at least min_samples = " + number(options.min_samples) +
                              " tracked frames");
  for (const TrackedDisplacement& s : samples) {
    require_finite("motion_fit.sample.t", s.t);
    require_finite("motion_fit.sample.d", s.d);
  }
  std::sort(samples.begin(), samples.end(),
            [](const TrackedDisplacement& a, const TrackedDisplacement& b) { return a.t < b.t; });
  const double pivot = options.use_scale_pivot ? options.scale_pivot
                                               : commanded.state(commanded.t_begin()).x;
  // Fit everything; hold what the frames cannot determine at its executed value and refit
  // (holding one parameter can make another determined, so the check runs until nothing changes).
  if (plan && plan->segments().empty())
    throw InvalidArgument("plan.segments", 0.0, "a plan given for the latency's velocity must not be empty");
  const Trajectory& velocity = plan ? *plan : commanded;
  MotionFitOptions o = options;
  bool hold_latency = false;
  std::vector<std::string> held;
  MotionFit fit = fit_once(commanded, velocity, samples, o, pivot, hold_latency);
  for (int round = 0; round < 2; ++round) {
    const bool lat_bad = !hold_latency && !(fit.latency_stderr <= options.max_latency_stderr);
    const bool scale_bad = o.fit_scale && !(fit.scale_stderr <= options.max_scale_stderr);
    if (!lat_bad && !scale_bad) break;
    // The worse-determined one first (relative to its bound): the other may then be fine.
    const bool hold_lat_now =
        lat_bad && (!scale_bad || fit.latency_stderr / options.max_latency_stderr >=
                                      fit.scale_stderr / options.max_scale_stderr);
    if (hold_lat_now) {
      hold_latency = true;
      held.push_back("latency");
    } else {
      o.fit_scale = false;
      held.push_back("scale");
    }
    fit = fit_once(commanded, velocity, samples, o, pivot, hold_latency);
  }
  fit.unobservable = held;
  fit.comparison = compare_to_executed(commanded, samples, fit, o, !hold_latency);
  return fit;
}

}  // namespace erfinv_stage
