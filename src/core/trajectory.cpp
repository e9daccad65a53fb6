#include "erfinv_stage/core/trajectory.hpp"

#include <algorithm>
#include <cmath>

#include <boost/math/quadrature/gauss_kronrod.hpp>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/resource_limits.hpp"

namespace erfinv_stage {

namespace {
// Segments are chained from computed end times; allow their rounding, nothing more.
double join_tolerance(double t) { return 1e-9 * (1.0 + std::fabs(t)); }
}  // namespace

Trajectory::Trajectory(std::vector<std::shared_ptr<const TrajectorySegment>> segments)
    : segments_(std::move(segments)) {
  for (std::size_t i = 0; i < segments_.size(); ++i) {
    if (!segments_[i]) throw InvalidArgument("trajectory segment " + std::to_string(i), NAN,
                                             "must not be null");
    if (i > 0) {
      const double gap = segments_[i]->t_begin() - segments_[i - 1]->t_end();
      if (std::fabs(gap) > join_tolerance(segments_[i]->t_begin()))
        throw InvalidArgument("trajectory segment " + std::to_string(i) + " time gap", gap,
                              "segments must join in time (|gap| <= " +
                                  number(join_tolerance(segments_[i]->t_begin())) + " s)");
    }
  }
}

double Trajectory::t_begin() const { return segments_.empty() ? 0.0 : segments_.front()->t_begin(); }
double Trajectory::t_end() const { return segments_.empty() ? 0.0 : segments_.back()->t_end(); }

TrajectoryState Trajectory::state(double t) const {
  if (segments_.empty()) throw InvalidArgument("trajectory segments", 0, "must not be empty");
  // First segment whose end is at or after t (binary search; segments are ordered in time).
  auto it = std::lower_bound(segments_.begin(), segments_.end(), t,
                             [](const std::shared_ptr<const TrajectorySegment>& s, double tt) {
                               return s->t_end() < tt;
                             });
  if (it == segments_.end()) --it;
  return (*it)->state(t);
}

std::vector<TrajectoryState> Trajectory::sample(double dt) const {
  require_positive("dt", dt);
  if (segments_.empty()) throw InvalidArgument("trajectory segments", 0, "must not be empty");
  const double t0 = t_begin(), t1 = t_end();
  const double n_intervals = std::ceil((t1 - t0) / dt - 1e-9);
  constexpr double kMaxSamples = static_cast<double>(limits::kTrajectorySamples);
  if (!(n_intervals + 1 <= kMaxSamples))
    throw InvalidArgument("dt", dt,
                          "gives more than " + number(kMaxSamples) + " samples over " +
                              number(t1 - t0) + " s (the cap on one request); must be >= " +
                              number((t1 - t0) / (kMaxSamples - 1)),
                          (t1 - t0) / (kMaxSamples - 1));
  const std::size_t n = static_cast<std::size_t>(std::max(0.0, n_intervals));
  std::vector<TrajectoryState> out;
  out.reserve(n + 1);
  for (std::size_t k = 0; k < n; ++k) out.push_back(state(t0 + static_cast<double>(k) * dt));
  out.push_back(state(t1));  // the end point itself, exactly once
  return out;
}

}  // namespace erfinv_stage

namespace erfinv_stage {

namespace {
// Largest |state.*member| over 2001 evenly spaced times of the segment, both ends included.
double sampled_peak(const TrajectorySegment& segment, double TrajectoryState::*member) {
  constexpr int kSamples = 2001;
  const double t0 = segment.t_begin(), span = segment.t_end() - segment.t_begin();
  double peak = 0;
  for (int k = 0; k < kSamples; ++k)
    peak = std::max(peak, std::fabs(segment.state(t0 + span * k / (kSamples - 1)).*member));
  return peak;
}
}  // namespace

double TrajectorySegment::peak_speed() const { return sampled_peak(*this, &TrajectoryState::v); }

double TrajectorySegment::peak_acceleration() const {
  return sampled_peak(*this, &TrajectoryState::a);
}

double TrajectorySegment::acceleration_squared_integral() const {
  if (!(t_end() > t_begin())) return 0.0;
  auto a2 = [this](double t) {
    const double a = state(t).a;
    return a * a;
  };
  // Adaptive: window profiles may have kinks (parabolic apex, dwell) inside the segment.
  return boost::math::quadrature::gauss_kronrod<double, 31>::integrate(a2, t_begin(), t_end(), 15,
                                                                        1e-12);
}

double Trajectory::peak_speed() const {
  double peak = 0;
  for (const auto& s : segments_) peak = std::max(peak, s->peak_speed());
  return peak;
}

double Trajectory::peak_acceleration() const {
  double peak = 0;
  for (const auto& s : segments_) peak = std::max(peak, s->peak_acceleration());
  return peak;
}

double Trajectory::control_effort() const {
  double e2 = 0;
  for (const auto& s : segments_) e2 += s->acceleration_squared_integral();
  return std::sqrt(e2);
}

}  // namespace erfinv_stage
