#include "erfinv_stage/timing/step_schedule.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <boost/math/tools/roots.hpp>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/resource_limits.hpp"

namespace erfinv_stage {

namespace {

constexpr double kCertificate = 10e-9;   // s: the guaranteed bound on every step time
constexpr double kSolveTolerance = 1e-9;  // s: the fallback solve's bracket width
constexpr double kGridSlack = StepGrid::kRounding;  // mm: a grid point this close to a segment end is reached

// True when the planned position 10 ns either side of t brackets x (in the segment's direction),
// i.e. the true crossing lies within 10 ns of t.
bool certified(const TrajectorySegment& seg, double t, double x, int d) {
  const double before = seg.state(std::max(seg.t_begin(), t - kCertificate)).x;
  const double after = seg.state(std::min(seg.t_end(), t + kCertificate)).x;
  if (d > 0) return before <= x + kGridSlack && after >= x - kGridSlack;
  return before >= x - kGridSlack && after <= x + kGridSlack;
}

// Bracketed solve of state(t).x = x over the segment (monotone), to 1 ns.
double solve_time(const TrajectorySegment& seg, double x, int d) {
  auto f = [&](double t) { return d * (seg.state(t).x - x); };
  const double a = seg.t_begin(), b = seg.t_end();
  const double fa = f(a), fb = f(b);
  if (fa >= 0) return a;
  if (fb <= 0) return b;
  boost::uintmax_t iterations = 200;
  auto tol = [](double lo, double hi) { return std::fabs(hi - lo) <= kSolveTolerance; };
  const auto r = boost::math::tools::toms748_solve(f, a, b, fa, fb, tol, iterations);
  return 0.5 * (r.first + r.second);
}

double step_time(const TrajectorySegment& seg, double x, int d, std::size_t* fallbacks) {
  double t = seg.time_at(x);
  if (std::isfinite(t)) t = std::clamp(t, seg.t_begin(), seg.t_end());
  if (std::isfinite(t) && certified(seg, t, x, d)) return t;
  ++*fallbacks;
  return solve_time(seg, x, d);
}

}  // namespace

const char* to_string(DriveLine line) {
  switch (line) {
    case DriveLine::kStep: return "STEP";
    case DriveLine::kDir: return "DIR";
    case DriveLine::kEnable: return "ENABLE";
    case DriveLine::kTrigger: return "TRIGGER";
  }
  return "?";
}

double StepSchedule::position_end() const {
  return count.empty() ? position_begin() : position_after(count.size() - 1);
}

std::vector<LineEdge> StepSchedule::edges() const {
  std::vector<LineEdge> out;
  out.reserve(2 * t.size() + dir_changes.size() + 2);
  std::size_t next_change = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    while (next_change < dir_changes.size() && dir_changes[next_change].before_step == k) {
      const DirChange& c = dir_changes[next_change++];
      out.push_back({c.t, DriveLine::kDir, dir_level(c.dir), static_cast<std::int32_t>(k)});
    }
    out.push_back({t[k], DriveLine::kStep, true, static_cast<std::int32_t>(k)});
    out.push_back({t[k] + drive.step_pulse_width, DriveLine::kStep, false,
                   static_cast<std::int32_t>(k)});
  }
  if (has_trigger) {
    out.push_back({trigger_rise, DriveLine::kTrigger, true, -1});
    out.push_back({trigger_fall, DriveLine::kTrigger, false, -1});
  }
  for (const double rise : frame_rise) {
    out.push_back({rise, DriveLine::kTrigger, true, kFramePulseStep});
    out.push_back({rise + frame_width, DriveLine::kTrigger, false, kFramePulseStep});
  }
  // Stable: edges generated in causal order keep it on equal times.
  std::stable_sort(out.begin(), out.end(),
                   [](const LineEdge& a, const LineEdge& b) { return a.t < b.t; });
  return out;
}

namespace {

void place_dir_changes(StepSchedule& s) {
  s.dir_changes.clear();
  s.initial_dir = s.dir.empty() ? 1 : s.dir.front();
  for (std::size_t k = 1; k < s.t.size(); ++k) {
    if (s.dir[k] == s.dir[k - 1]) continue;
    // Midway through the allowed window [prev + hold, next - setup]: the most margin both sides.
    const double lo = s.t[k - 1] + s.drive.dir_hold, hi = s.t[k] - s.drive.dir_setup;
    const double at = lo <= hi ? 0.5 * (lo + hi) : 0.5 * (s.t[k - 1] + s.t[k]);
    s.dir_changes.push_back({at, s.dir[k], k});
  }
}

void place_frame_pulses(StepSchedule& s, const TriggerConfig& c) {
  s.frame_rise.clear();
  s.frame_width = 0;
  if (c.pre_frames == 0 && c.post_frames == 0) return;
  require_in_range("trigger pre_frames", c.pre_frames, 0, 1000);
  require_in_range("trigger post_frames", c.post_frames, 0, 1000);
  if (c.mode != TriggerConfig::Mode::kWidth)
    throw InvalidArgument("trigger pre_frames + post_frames", c.pre_frames + c.post_frames,
                          "frame pulses need trigger_mode width (the pulse is the exposure)");
  require_non_negative("trigger min_frame_period", c.min_frame_period);
  require_at_least("trigger frame_period (the camera's min_frame_period)", c.frame_period,
                   std::max(c.min_frame_period, 1e-9));
  require_positive("trigger frame_width", c.frame_width);
  if (!(c.frame_width < c.frame_period))
    throw InvalidArgument("trigger frame_width", c.frame_width,
                          "must be < frame_period " + number(c.frame_period) + " s");
  for (int k = c.pre_frames; k >= 1; --k) s.frame_rise.push_back(s.trigger_rise - k * c.frame_period);
  for (int k = 1; k <= c.post_frames; ++k)
    s.frame_rise.push_back(s.trigger_fall + k * c.frame_period - c.frame_width);
  s.frame_width = c.frame_width;
  if (s.frame_rise.front() < s.t_begin)
    throw InvalidArgument("trigger pre_frames * frame_period", c.pre_frames * c.frame_period,
                          "the first frame pulse must not start before the move (at most " +
                              number(s.trigger_rise - s.t_begin) + " s before the exposure)");
  if (s.frame_rise.back() + c.frame_width > s.t_end)
    throw InvalidArgument("trigger post_frames * frame_period", c.post_frames * c.frame_period,
                          "the last frame pulse must end within the move (at most " +
                              number(s.t_end - s.trigger_fall) + " s after the exposure)");
}

void place_trigger(StepSchedule& s, const std::optional<ExposureWindow>& exposure,
                   const TriggerConfig& trigger) {
  s.has_trigger = trigger.enabled && exposure.has_value();
  if (!s.has_trigger) return;
  require_finite("exposure start", exposure->start);
  require_finite("exposure end", exposure->end);
  if (!(exposure->end > exposure->start))
    throw InvalidArgument("exposure end", exposure->end,
                          "must be after the exposure start " + number(exposure->start) + " s");
  s.trigger_rise = exposure->start;
  if (trigger.mode == TriggerConfig::Mode::kWidth) {
    s.trigger_fall = exposure->end;
  } else {
    require_positive("trigger pulse_width", trigger.pulse_width);
    s.trigger_fall = exposure->start + trigger.pulse_width;
  }
  place_frame_pulses(s, trigger);
}

}  // namespace

StepSchedule build_step_schedule(const Trajectory& move, const DriveConfig& drive, double x_origin,
                                 std::int64_t count_begin,
                                 const std::optional<ExposureWindow>& exposure,
                                 const TriggerConfig& trigger) {
  drive.validate();
  require_finite("x_origin", x_origin);
  if (move.segments().empty()) throw InvalidArgument("move segments", 0, "must not be empty");
  StepSchedule s;
  s.drive = drive;
  s.t_begin = move.t_begin();
  s.t_end = move.t_end();
  s.x_origin = x_origin;
  s.count_begin = count_begin;
  const StepGrid grid = s.grid();

  const double x_start = move.state(s.t_begin).x;
  require_finite("move start position", x_start);
  if (!grid.at(x_start, count_begin))
    throw InvalidArgument("move start position", x_start,
                          "must be within half a step (" + number(grid.half_step()) +
                              " mm) of the carriage's step position " +
                              number(s.position_begin()) + " mm");

  // The step count before any allocation (segments are monotone): the cap, then one reserve.
  double distance = 0;
  for (const auto& segp : move.segments()) {
    const double x_begin = segp->state(segp->t_begin()).x, x_end = segp->state(segp->t_end()).x;
    require_finite("segment end position", x_end);
    distance += std::fabs(x_end - x_begin);
  }
  const double steps = distance * drive.steps_per_mm;
  require_within_cap("step count", steps, limits::kSteps,
                     number(distance) + " mm of travel at " + number(drive.steps_per_mm) +
                         " steps/mm; lower steps_per_mm or the distance");
  const std::size_t room = static_cast<std::size_t>(steps) + move.segments().size() + 1;
  s.t.reserve(room);
  s.dir.reserve(room);
  s.v.reserve(room);
  s.count.reserve(room);

  std::int64_t n = count_begin;
  for (const auto& segp : move.segments()) {
    const TrajectorySegment& seg = *segp;
    const int d = seg.direction();
    if (d == 0) continue;
    const double x_end = seg.state(seg.t_end()).x;
    for (;;) {
      const std::int64_t next = n + d;
      const double x = grid.position(next);
      if (d > 0 ? x > x_end + kGridSlack : x < x_end - kGridSlack) break;
      if (s.t.size() >= room)  // rounding at the ends cannot add this many; a guard, not a cap
        throw InvalidArgument("step count", static_cast<double>(s.t.size()),
                              "exceeds the " + number(static_cast<double>(room)) +
                                  " steps the move's distance allows");
      const double t = step_time(seg, x, d, &s.numeric_fallbacks);
      s.t.push_back(t);
      s.dir.push_back(static_cast<std::int8_t>(d));
      s.v.push_back(seg.state(t).v);
      s.count.push_back(next);
      n = next;
    }
  }
  place_dir_changes(s);
  place_trigger(s, exposure, trigger);
  return s;
}

StepSchedule build_step_schedule(const CapturePlan& plan, const DriveConfig& drive,
                                 const TriggerConfig& trigger) {
  const double x0 = plan.move.state(plan.move.t_begin()).x;
  return build_step_schedule(plan.move, drive, x0, 0,
                             ExposureWindow{plan.exposure_start, plan.exposure_end}, trigger);
}

StepSchedule step_schedule_from_times(const DriveConfig& drive, double x_origin,
                                      std::int64_t count_begin, double t_begin, double t_end,
                                      std::vector<double> t, std::vector<std::int8_t> dir) {
  drive.validate();
  require_within_cap("step count", static_cast<double>(t.size()), limits::kSteps,
                     "split the move");
  if (t.size() != dir.size())
    throw InvalidArgument("step directions", static_cast<double>(dir.size()),
                          "must have one per step time (" + std::to_string(t.size()) + ")");
  StepSchedule s;
  s.drive = drive;
  s.t_begin = t_begin;
  s.t_end = t_end;
  s.x_origin = x_origin;
  s.count_begin = count_begin;
  s.t = std::move(t);
  s.dir = std::move(dir);
  s.v.resize(s.t.size());
  s.count.resize(s.t.size());
  std::int64_t n = count_begin;
  for (std::size_t k = 0; k < s.t.size(); ++k) {
    require_finite("step " + std::to_string(k) + " time", s.t[k]);
    if (s.dir[k] != 1 && s.dir[k] != -1)
      throw InvalidArgument("step " + std::to_string(k) + " direction", s.dir[k], "must be +1 or -1");
    n += s.dir[k];
    s.count[k] = n;
    const double dt = k > 0 ? s.t[k] - s.t[k - 1] : s.t[k] - t_begin;
    s.v[k] = dt > 0 ? s.dir[k] * drive.step_mm() / dt : 0.0;
  }
  place_dir_changes(s);
  return s;
}

}  // namespace erfinv_stage
