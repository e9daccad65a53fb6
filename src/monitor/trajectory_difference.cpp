#include "erfinv_stage/monitor/trajectory_difference.hpp"

#include <algorithm>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

namespace {

// Cubic Hermite between samples p and q at time t (p.t <= t <= q.t, p.t < q.t).
double hermite(const TrajectoryState& p, const TrajectoryState& q, double t) {
  const double h = q.t - p.t;
  const double s = (t - p.t) / h;
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * p.x + (s3 - 2 * s2 + s) * h * p.v + (-2 * s3 + 3 * s2) * q.x +
         (s3 - s2) * h * q.v;
}

}  // namespace

Curve position_difference(const std::vector<TrajectoryState>& a,
                          const std::vector<TrajectoryState>& b, double scale) {
  Curve out;
  if (a.empty() || b.empty()) return out;
  for (std::size_t i = 1; i < b.size(); ++i)
    if (!(b[i].t > b[i - 1].t))
      throw InvalidArgument("trajectory t[" + std::to_string(i) + "]", b[i].t,
                            "must be greater than t[" + std::to_string(i - 1) + "] = " +
                                number(b[i - 1].t));
  out.x.reserve(a.size());
  out.y.reserve(a.size());
  const auto later = [](double t, const TrajectoryState& x) { return t < x.t; };
  for (const TrajectoryState& s : a) {
    if (s.t < b.front().t || s.t > b.back().t) continue;
    // q: the first sample after s.t (none at b's last time: b's last position).
    const auto q = std::upper_bound(b.begin(), b.end(), s.t, later);
    const double xb = q == b.end() ? b.back().x : hermite(*(q - 1), *q, s.t);
    out.x.push_back(s.t);
    out.y.push_back((s.x - xb) * scale);
  }
  return out;
}

Curve position_difference(const std::vector<TrajectoryState>& a, const Trajectory& b, double scale) {
  Curve out;
  for (const TrajectoryState& s : a) {
    if (s.t < b.t_begin() || s.t > b.t_end()) continue;
    out.x.push_back(s.t);
    out.y.push_back((s.x - b.state(s.t).x) * scale);
  }
  return out;
}

}  // namespace erfinv_stage
