#include "erfinv_stage/timing/motion_resampler.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/finite_difference.hpp"

namespace erfinv_stage {

namespace {
// Motion already passed by the cursor is dropped in chunks of at least this many samples.
constexpr std::size_t kCompactSamples = 4096;
}  // namespace

MotionResampler::MotionResampler(const PlanClock& clock, double dt) : clock_(clock), dt_(dt) {
  require_positive("executed sample dt", dt);
}

double MotionResampler::time_of(std::size_t j) const {
  return clock_.plan_time(motion_[j - motion_offset_].t_ns);
}

void MotionResampler::add(const MotionSample* samples, std::size_t n) {
  if (finished_) throw InvalidArgument("motion samples after finish", static_cast<double>(n), "must be 0");
  if (n == 0) return;
  motion_.insert(motion_.end(), samples, samples + n);
  if (added_ == 0) t_first_ = clock_.plan_time(samples[0].t_ns);
  added_ += n;
  extend(false, 0, 0);
  if (j_ - motion_offset_ >= kCompactSamples) {
    motion_.erase(motion_.begin(), motion_.begin() + static_cast<std::ptrdiff_t>(j_ - motion_offset_));
    motion_offset_ = j_;
  }
}

// The loop of resample_motion, resumable: the same times, the same cursor, the same join.
void MotionResampler::extend(bool finishing, double t_last, std::size_t n_dt) {
  if (done_grid_ || added_ == 0) return;
  for (std::size_t i = t_.size();; ++i) {
    if (finishing && i > n_dt + 1) break;
    double ti = t_first_ + static_cast<double>(i) * dt_;
    if (finishing) ti = std::min(ti, t_last);
    if (!t_.empty() && ti <= t_.back()) {
      if (finishing) break;
      return;  // not representable apart from the last one: left to finish()
    }
    while (j_ + 1 < added_ && time_of(j_ + 1) <= ti) ++j_;
    // A later sample could still move the cursor past ti: undecided until one comes after it.
    if (!finishing && j_ + 1 >= added_) return;
    double xi = motion_[j_ - motion_offset_].x;
    if (j_ + 1 < added_) {
      const double ta = time_of(j_), tb = time_of(j_ + 1);
      const double xa = motion_[j_ - motion_offset_].x, xb = motion_[j_ + 1 - motion_offset_].x;
      if (tb > ta) xi += (xb - xa) * std::clamp((ti - ta) / (tb - ta), 0.0, 1.0);
    }
    t_.push_back(ti);
    x_.push_back(xi);
  }
  done_grid_ = true;
}

void MotionResampler::finish(double t_end) {
  if (finished_) return;
  if (added_ == 0) throw InvalidArgument("executed motion samples", 0, "must be >= 1");
  require_finite("executed t_end", t_end);
  const double t_last = std::max(time_of(added_ - 1), t_end);
  const std::size_t n_dt = static_cast<std::size_t>(std::floor((t_last - t_first_) / dt_));
  extend(true, t_last, n_dt);
  finished_ = true;
}

std::size_t MotionResampler::ready() const {
  if (finished_) return t_.size();
  return t_.size() >= 2 ? t_.size() - 2 : 0;
}

double MotionResampler::ready_until() const {
  const std::size_t r = ready();
  return r > 0 ? t_[r - 1] : -std::numeric_limits<double>::infinity();
}

std::vector<TrajectoryState> MotionResampler::states(std::size_t begin, std::size_t end) const {
  end = std::min(end, ready());
  if (begin >= end) return {};
  // finite_difference is local (neighbours only): a window two samples wider on each side gives
  // v and a of [begin, end) exactly as over the whole grid.
  const std::size_t w0 = begin >= 2 ? begin - 2 : 0, w1 = std::min(t_.size(), end + 2);
  const std::vector<double> t(t_.begin() + static_cast<std::ptrdiff_t>(w0), t_.begin() + static_cast<std::ptrdiff_t>(w1));
  const std::vector<double> x(x_.begin() + static_cast<std::ptrdiff_t>(w0), x_.begin() + static_cast<std::ptrdiff_t>(w1));
  const std::vector<double> v = finite_difference(t, x);
  const std::vector<double> a = finite_difference(t, v);
  std::vector<TrajectoryState> out;
  out.reserve(end - begin);
  for (std::size_t k = begin; k < end; ++k) out.push_back({t_[k], x_[k], v[k - w0], a[k - w0]});
  return out;
}

MotionResampler::Positions MotionResampler::next_positions() {
  const std::size_t n = known();
  if (n == 0 || n <= sliced_) return {};
  const auto from = static_cast<std::ptrdiff_t>(sliced_ == 0 ? 0 : sliced_ - 1);
  Positions out{{t_.begin() + from, t_.end()}, {x_.begin() + from, x_.end()}};
  sliced_ = n;
  return out;
}

}  // namespace erfinv_stage
