#include "erfinv_stage/core/sampled_segment.hpp"

#include <algorithm>
#include <cmath>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

SampledSegment::SampledSegment(std::vector<TrajectoryState> samples) : s_(std::move(samples)) {
  if (s_.size() < 2)
    throw InvalidArgument("sampled segment samples", static_cast<double>(s_.size()), "must be >= 2");
  for (std::size_t i = 0; i < s_.size(); ++i) {
    const TrajectoryState& p = s_[i];
    require_finite("sampled segment t", p.t);
    require_finite("sampled segment x", p.x);
    require_finite("sampled segment v", p.v);
    require_finite("sampled segment a", p.a);
    if (i > 0 && !(p.t > s_[i - 1].t))
      throw InvalidArgument("sampled segment t", p.t,
                            "must increase strictly (previous " + number(s_[i - 1].t) + " s)");
  }
  const double dx = s_.back().x - s_.front().x;
  direction_ = dx > 0 ? 1 : (dx < 0 ? -1 : 0);
  for (std::size_t i = 1; i < s_.size(); ++i) {
    const double step = s_[i].x - s_[i - 1].x;
    if (step * direction_ < 0 || (direction_ == 0 && step != 0))
      throw InvalidArgument("sampled segment x", s_[i].x,
                            "must be monotone (turns back at t " + number(s_[i].t) + " s)");
  }
}

TrajectoryState SampledSegment::state(double t) const {
  if (!(t > s_.front().t)) return {s_.front().t, s_.front().x, s_.front().v, s_.front().a};
  if (!(t < s_.back().t)) return s_.back();
  const auto hi = std::upper_bound(s_.begin(), s_.end(), t,
                                   [](double v, const TrajectoryState& p) { return v < p.t; });
  const TrajectoryState& b = *hi;
  const TrajectoryState& a = *(hi - 1);
  const double w = (t - a.t) / (b.t - a.t);
  return {t, a.x + w * (b.x - a.x), a.v + w * (b.v - a.v), a.a + w * (b.a - a.a)};
}

double SampledSegment::time_at(double x) const {
  if (direction_ == 0) return s_.front().t;
  // The first sample at or past x in the direction of travel (x is monotone).
  const auto past = std::partition_point(
      s_.begin(), s_.end(), [&](const TrajectoryState& p) { return (p.x - x) * direction_ < 0; });
  if (past == s_.begin()) return s_.front().t;
  if (past == s_.end()) return s_.back().t;
  const TrajectoryState& a = *(past - 1);
  const TrajectoryState& b = *past;
  return a.t + (b.t - a.t) * (x - a.x) / (b.x - a.x);
}

}  // namespace erfinv_stage
