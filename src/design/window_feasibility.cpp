#include "window_feasibility.hpp"

#include <boost/math/tools/roots.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

WindowBounds bounds_at(const StageLimits& l, double tau, double gamma, double v_e, double crawl) {
  return {window_acceleration_bound(l, tau, gamma, v_e), std::max(l.v_min, crawl), l.v_max};
}

// The p in [lo, hi] where g changes sign (g(lo) and g(hi) of opposite signs), on the side
// where `feasible(p)` holds; NaN (no nearest value to name) when [lo, hi] is not a finite
// bracket, which toms748 would throw on as a std::domain_error.
double root(const std::function<double(double)>& g, double lo, double hi,
            const std::function<bool(double)>& feasible) {
  if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi)) return NAN;
  const double g_lo = g(lo), g_hi = g(hi);
  if (!(std::isfinite(g_lo) && std::isfinite(g_hi))) return NAN;
  if (g_lo == 0) return lo;
  if (g_hi == 0) return hi;
  if ((g_lo > 0) == (g_hi > 0)) return NAN;
  std::uintmax_t iters = 200;
  const auto r = boost::math::tools::toms748_solve(
      g, lo, hi, boost::math::tools::eps_tolerance<double>(40), iters);
  return feasible(r.first) ? r.first : r.second;
}

// A nearest feasible value moved 1e-5 into the feasible side: the optimiser keeps margins of
// 1e-7 to the limits, and its crawl for a rest takes a sliver of the window.
constexpr double kInside = 1e-5;

// The smallest acceleration bound with which the window, entered at v_e with speeds >= v_lo,
// lasts tau: the other knob of a window too fast to fill tau.
std::string a_hint(double tau, double gamma, double v_e, const WindowBounds& b) {
  auto g = [&](double a) {
    return std::min(slowest_half_window(v_e, gamma, {a, b.v_lo, b.v_hi}), 1e3 * tau) - tau / 2;
  };
  double hi = b.a;
  for (int k = 0; k < 200 && g(hi) < 0; ++k) hi *= 2;
  if (g(hi) < 0) return "";
  const double a = root(g, b.a, hi, [&](double x) { return g(x) >= 0; }) * (1 + kInside);
  if (std::isnan(a)) return "";
  return "; or a_max >= " + number(a) + " mm/s^2";
}

std::string a_text(const StageLimits& l, double a) {
  return l.a_max > 0 ? "a_max = " + number(l.a_max) + " mm/s^2"
                     : "no a_max (the window keeps to the stop-and-go profiles' " + number(a) +
                           " mm/s^2)";
}

}  // namespace

double window_acceleration_bound(const StageLimits& l, double tau, double gamma, double v_e) {
  if (l.a_max > 0) return l.a_max;
  // 0.1 % above: room for the crawl that stands for dwell's rest (optimal_rtd.hpp).
  return 1.001 * std::max(v_e * v_e / (2 * gamma), 8 * gamma / (tau * tau));
}

double slowest_half_window(double v_e, double gamma, const WindowBounds& b) {
  const double lo = std::min(b.v_lo, v_e);
  const double d = (v_e * v_e - lo * lo) / (2 * b.a);
  if (d <= gamma) return lo > 0 ? (v_e - lo) / b.a + (gamma - d) / lo : kInf;
  return (v_e - std::sqrt(v_e * v_e - 2 * b.a * gamma)) / b.a;
}

double fastest_half_window(double v_e, double gamma, const WindowBounds& b) {
  if (b.v_hi > 0) {
    const double hi = std::max(b.v_hi, v_e);
    const double d = (hi * hi - v_e * v_e) / (2 * b.a);
    if (d <= gamma) return (hi - v_e) / b.a + (gamma - d) / hi;
  }
  return (std::sqrt(v_e * v_e + 2 * b.a * gamma) - v_e) / b.a;
}

void require_feasible_window(double tau, double gamma, double v_e, const StageLimits& l,
                             double crawl) {
  require_positive("crawl speed", crawl);
  require_positive("tau", tau);
  require_positive("gamma", gamma);
  require_positive("entry_speed", v_e);
  if (l.v_max > 0 && v_e > l.v_max)
    throw InvalidArgument("entry_speed", v_e, "must be <= v_max = " + number(l.v_max) + " mm/s",
                          l.v_max);
  if (v_e < l.v_min)
    throw InvalidArgument("entry_speed", v_e,
                          "must be >= v_min = " + number(l.v_min) +
                              " mm/s (the window's speeds may not fall below it)",
                          l.v_min);
  const double half = tau / 2;
  const WindowBounds b = bounds_at(l, tau, gamma, v_e, crawl);
  const double slow = slowest_half_window(v_e, gamma, b);
  const double fast = fastest_half_window(v_e, gamma, b);
  if (half > slow) {
    // It cannot slow down enough. v_min binds when the window would fit without it.
    if (l.v_min > crawl && slowest_half_window(v_e, gamma, {b.a, crawl, b.v_hi}) >= half) {
      auto g = [&](double v) {
        return std::min(slowest_half_window(v_e, gamma, {b.a, v, b.v_hi}), 1e3 * tau) - half;
      };
      const double best =
          root(g, crawl, l.v_min, [&](double v) { return g(v) >= 0; }) * (1 - kInside);
      throw InvalidArgument(
          "v_min", l.v_min,
          "no exposure window of tau = " + number(tau) + " s over 2 gamma = " +
              number(2 * gamma) + " mm keeps every speed >= v_min (the window would last at most " +
              number(2 * slow) + " s, entered at " + number(v_e) + " mm/s with " + a_text(l, b.a) +
              "); largest feasible v_min = " + number(best) + " mm/s" +
              a_hint(tau, gamma, v_e, b),
          best);
    }
    // Infinite (it can stop) below some speed: capped, so the bracket finds that edge.
    auto g = [&](double v) {
      return std::min(slowest_half_window(v, gamma, bounds_at(l, tau, gamma, v, crawl)),
                      1e3 * tau) -
             half;
    };
    const double lo = std::max(l.v_min, crawl);
    const double best =
        g(lo) >= 0 ? root(g, lo, v_e, [&](double v) { return g(v) >= 0; }) * (1 - kInside) : NAN;
    throw InvalidArgument(
        "entry_speed", v_e,
        "with " + a_text(l, b.a) + " the window cannot slow down from " + number(v_e) +
            " mm/s enough to last tau = " + number(tau) + " s (at most " + number(2 * slow) +
            " s)" +
            (std::isnan(best) ? std::string("; no entry speed fits")
                              : "; largest feasible entry_speed = " + number(best) + " mm/s") +
            a_hint(tau, gamma, v_e, b),
        best);
  }
  if (half < fast) {
    if (l.v_max > 0 && gamma / l.v_max > half)
      throw InvalidArgument("v_max", l.v_max,
                            "the window of 2 gamma = " + number(2 * gamma) +
                                " mm cannot be crossed in tau = " + number(tau) +
                                " s below it; smallest feasible v_max = " +
                                number(2 * gamma / tau) + " mm/s (with unlimited acceleration)",
                            2 * gamma / tau);
    auto g = [&](double v) {
      return fastest_half_window(v, gamma, bounds_at(l, tau, gamma, v, crawl)) - half;
    };
    const double hi = l.v_max > 0 ? l.v_max : 1e6 * v_e;
    const double best =
        g(hi) <= 0 ? root(g, v_e, hi, [&](double v) { return g(v) <= 0; }) * (1 + kInside) : NAN;
    throw InvalidArgument(
        "entry_speed", v_e,
        "with " + a_text(l, b.a) + " the window cannot speed up from " + number(v_e) +
            " mm/s enough to cross 2 gamma = " + number(2 * gamma) + " mm in tau = " +
            number(tau) + " s (it takes at least " + number(2 * fast) + " s)" +
            (std::isnan(best) ? std::string("; no entry speed fits")
                              : "; smallest feasible entry_speed = " + number(best) + " mm/s"),
        best);
  }
}

}  // namespace erfinv_stage
