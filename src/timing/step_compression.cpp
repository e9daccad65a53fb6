#include "erfinv_stage/timing/step_compression.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Fit {
  std::size_t n = 0;
  std::int64_t interval = 0, add = 0;
  int fail = 0;  // the step that broke the run wants a larger (+1) or smaller (-1) add; 0: none
};

// Exact targets in ticks relative to `pos`, the tick of the step before the segment.
class Fitter {
 public:
  Fitter(const std::vector<double>& targets, double err, double min_interval)
      : T_(targets), err_(err), m_(min_interval) {}

  // The longest run of steps i .. limit-1 that one integer (interval, add) can hit, for this add.
  Fit longest(std::size_t i, std::size_t limit, std::int64_t pos, std::int64_t add,
              bool first_step) const {
    double lo_i = -kInf, hi_i = kInf;
    const double A = static_cast<double>(add);
    Fit f;
    f.add = add;
    std::size_t j = 0;
    for (; i + j < limit; ++j) {
      const double jj = static_cast<double>(j);
      const double c = jj * (jj + 1) / 2;
      const double tj = T_[i + j] - static_cast<double>(pos);
      const double lo = (tj - err_ - c * A) / (jj + 1);
      const double hi = (tj + err_ - c * A) / (jj + 1);
      // The gap before this step, interval + j * add, must keep the drive's minimum.
      const double lo_gap = (first_step && j == 0) ? -kInf : m_ - jj * A;
      const double new_lo = std::max(lo, lo_gap);
      const double nlo = std::max(lo_i, new_lo), nhi = std::min(hi_i, hi);
      if (std::ceil(nlo) > std::floor(nhi)) {
        if (new_lo > hi_i) f.fail = +1;       // this step is later than the run can reach
        else if (hi < lo_i) f.fail = -1;      // earlier
        else f.fail = (0.5 * (new_lo + hi) > 0.5 * (lo_i + hi_i)) ? +1 : -1;
        break;
      }
      lo_i = nlo;
      hi_i = nhi;
    }
    f.n = j;
    if (j > 0) {
      // The integer interval nearest the middle of what every step allows.
      const double lo = std::ceil(lo_i), hi = std::floor(hi_i);
      const double mid = std::isfinite(lo_i) ? std::round(0.5 * (lo_i + hi_i)) : hi;
      f.interval = static_cast<std::int64_t>(std::clamp(mid, lo, hi));
    }
    return f;
  }

 private:
  const std::vector<double>& T_;
  double err_, m_;
};

}  // namespace

CompressedSchedule compress_steps(const StepSchedule& s, const CompressionConfig& config) {
  require_positive("compression tick", config.tick);
  require_at_least("compression max_error", config.max_error, config.tick);
  if (config.max_count < 1) throw InvalidArgument("compression max_count", 0, "must be >= 1");
  CompressedSchedule out;
  out.config = config;
  out.t_begin = s.t_begin;
  out.steps = s.size();
  const std::size_t N = s.size();
  // The fit holds whole ticks in doubles and int64s: exact up to 2^53 ticks. Beyond it the
  // interval cast was UB (a step at 4e299 ticks).
  const double span = kMaxExactTicks * config.tick;  // s
  const std::string range = " (2^53 ticks of " + number(config.tick) + " s, the compressed stream's range)";
  require_finite("schedule t_begin", s.t_begin);
  if (!(config.max_error <= span))
    throw InvalidArgument("compression max_error", config.max_error,
                          "must be <= " + number(span) + " s" + range, span);
  std::vector<double> T(N);
  for (std::size_t k = 0; k < N; ++k) {
    T[k] = (s.t[k] - s.t_begin) / config.tick;
    if (!(std::fabs(T[k]) <= kMaxExactTicks))
      throw InvalidArgument("step " + std::to_string(k) + " time", s.t[k],
                            "must be within " + number(span) + " s of t_begin = " +
                                number(s.t_begin) + " s" + range,
                            s.t_begin + std::copysign(span, s.t[k] - s.t_begin));
  }
  // A picosecond inside the bound, so that rounding in the tick arithmetic never reports more.
  const double err = config.max_error / config.tick - 1e-3;
  // Whole ticks, rounded down: the stream's intervals are never shorter than this.
  const double m = std::floor(s.drive.min_step_interval() / config.tick + 1e-9);
  if (!(m <= kMaxExactTicks))
    throw InvalidArgument("drive min_step_interval", s.drive.min_step_interval(),
                          "must be <= " + number(span) + " s" + range, span);
  Fitter fitter(T, err, m);

  std::int64_t pos = 0;
  std::size_t i = 0;
  while (i < N) {
    std::size_t limit = i;
    while (limit < N && s.dir[limit] == s.dir[i] && limit - i < config.max_count) ++limit;
    const bool first = (i == 0);
    // Start from the schedule's own curvature (second difference), then search the add like
    // Klipper's compress_bisect_add: grow the step until the failure side flips, then bisect.
    std::int64_t add = 0;
    if (i + 2 < limit) add = std::llround(T[i + 2] - 2 * T[i + 1] + T[i]);
    Fit best = fitter.longest(i, limit, pos, add, first);
    std::int64_t lo_add = std::numeric_limits<std::int64_t>::min() / 4;
    std::int64_t hi_add = std::numeric_limits<std::int64_t>::max() / 4;
    bool lo_known = false, hi_known = false;
    std::int64_t step = 1;
    Fit cur = best;
    for (int iter = 0; iter < 96 && cur.fail != 0; ++iter) {
      if (cur.fail > 0) { lo_add = cur.add + 1; lo_known = true; }
      else { hi_add = cur.add - 1; hi_known = true; }
      if (lo_add > hi_add) break;
      std::int64_t next;
      if (lo_known && hi_known) next = lo_add + (hi_add - lo_add) / 2;
      else if (lo_known) next = std::max(lo_add, cur.add + step);
      else next = std::min(hi_add, cur.add - step);
      if (step <= hi_add / 2 - lo_add / 2) step *= 2;  // no wider than the add range: no overflow
      cur = fitter.longest(i, limit, pos, next, first);
      if (cur.n > best.n || (cur.n == best.n && std::llabs(cur.add) < std::llabs(best.add)))
        best = cur;
    }
    StepSegment seg;
    seg.dir = s.dir[i];
    if (best.n == 0) {
      // Only an unvalidated schedule (a step closer than the drive's minimum) gets here: keep the
      // minimum interval; the measured error shows the miss.
      seg.interval = std::max<std::int64_t>(first ? 0 : static_cast<std::int64_t>(m),
                                            std::llround(T[i] - static_cast<double>(pos)));
      seg.count = 1;
      seg.add = 0;
    } else {
      seg.interval = best.interval;
      seg.count = static_cast<std::uint32_t>(best.n);
      seg.add = best.add;
    }
    // Advance exactly as the decoder will, measuring the error on the way.
    std::int64_t interval = seg.interval;
    for (std::uint32_t j = 0; j < seg.count; ++j) {
      pos += interval;
      interval += seg.add;
      const double e = std::fabs(static_cast<double>(pos) - T[i + j]) * config.tick;
      out.max_abs_error = std::max(out.max_abs_error, e);
    }
    out.segments.push_back(seg);
    i += seg.count;
  }
  return out;
}

DecompressedSteps decompress_steps(const CompressedSchedule& c) {
  DecompressedSteps d;
  d.t.reserve(c.steps);
  d.dir.reserve(c.steps);
  d.ticks.reserve(c.steps);
  std::int64_t pos = 0;
  for (const StepSegment& s : c.segments) {
    std::int64_t interval = s.interval;
    for (std::uint32_t j = 0; j < s.count; ++j) {
      pos += interval;
      interval += s.add;
      d.ticks.push_back(pos);
      d.t.push_back(c.t_begin + static_cast<double>(pos) * c.config.tick);
      d.dir.push_back(s.dir);
    }
  }
  return d;
}

}  // namespace erfinv_stage
