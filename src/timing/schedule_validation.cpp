#include "erfinv_stage/timing/schedule_validation.hpp"

#include <cmath>
#include <string>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

namespace {

// Step times from a closed form sit exactly on a limit when the plan flies at the drive's
// top speed; do not fail those on rounding.
constexpr double kRounding = 1e-12;  // s

std::string at_step(std::size_t k, double t) {
  return "step " + std::to_string(k) + " at t = " + number(t) + " s";
}

std::string allowed(const DriveConfig& d) {
  return "the drive allows at most " + number(d.max_speed()) + " mm/s (max_step_rate " +
         number(d.max_step_rate) + " steps/s, step pulse " + number(d.step_pulse_width) +
         " s + min inactive " + number(d.min_pulse_width) + " s, " + number(d.steps_per_mm) +
         " steps/mm)";
}

}  // namespace

void validate_step_schedule(const StepSchedule& s) {
  const DriveConfig& d = s.drive;
  d.validate();
  if (s.dir.size() != s.t.size() || s.count.size() != s.t.size())
    throw InvalidArgument("schedule arrays", static_cast<double>(s.dir.size()),
                          "must have one direction and count per step (" +
                              std::to_string(s.t.size()) + " steps)");
  // Every edge within the engine's clock range of t_begin (a step at 1e299 s once reached the
  // tick conversions).
  require_finite("schedule t_begin", s.t_begin);
  const auto in_range = [&](const std::string& what, double t) {
    if (!(std::fabs(t - s.t_begin) <= kMaxScheduleSpan))
      throw InvalidArgument(what, t,
                            "must be within " + number(kMaxScheduleSpan) + " s of t_begin = " +
                                number(s.t_begin) + " s (2^53 ns, the step engine's clock range)",
                            s.t_begin + std::copysign(kMaxScheduleSpan, t - s.t_begin));
  };
  in_range("schedule t_end", s.t_end);
  const double min_interval = d.min_step_interval();
  const double h = d.step_mm();
  std::size_t change = 0;
  for (std::size_t k = 0; k < s.t.size(); ++k) {
    require_finite(at_step(k, s.t[k]) + ": time", s.t[k]);
    in_range(at_step(k, s.t[k]) + ": time", s.t[k]);
    if (k == 0) continue;
    const double dt = s.t[k] - s.t[k - 1];
    if (!(dt > 0))
      throw InvalidArgument(at_step(k, s.t[k]) + ": interval", dt,
                            "step times must increase strictly; " + allowed(d), d.max_speed());
    if (dt < min_interval - kRounding)
      throw InvalidArgument(at_step(k, s.t[k]) + ": speed", h / dt,
                            "exceeds the drive: interval " + number(dt) + " s < minimum " +
                                number(min_interval) + " s; " + allowed(d),
                            d.max_speed());
    const double inactive = dt - d.step_pulse_width;
    if (inactive < d.min_pulse_width - kRounding)
      throw InvalidArgument(at_step(k, s.t[k]) + ": STEP inactive time", inactive,
                            "must be >= min_pulse_width " + number(d.min_pulse_width) + " s; " +
                                allowed(d),
                            d.max_speed());
    if (s.dir[k] != s.dir[k - 1]) {
      while (change < s.dir_changes.size() && s.dir_changes[change].before_step < k) ++change;
      if (change >= s.dir_changes.size() || s.dir_changes[change].before_step != k)
        throw InvalidArgument(at_step(k, s.t[k]) + ": DIR change", NAN,
                              "the direction reverses but no DIR edge precedes the step");
      const double t_dir = s.dir_changes[change].t;
      in_range(at_step(k, s.t[k]) + ": DIR change time", t_dir);
      const double hold = t_dir - s.t[k - 1], setup = s.t[k] - t_dir;
      const std::string reversal = "; a reversal needs its neighbouring steps >= " +
                                   number(d.dir_hold + d.dir_setup) + " s apart; " + allowed(d);
      if (hold < d.dir_hold - kRounding)
        throw InvalidArgument(at_step(k, s.t[k]) + ": DIR hold time", hold,
                              "must be >= dir_hold " + number(d.dir_hold) + " s" + reversal,
                              d.max_speed());
      if (setup < d.dir_setup - kRounding)
        throw InvalidArgument(at_step(k, s.t[k]) + ": DIR setup time", setup,
                              "must be >= dir_setup " + number(d.dir_setup) + " s" + reversal,
                              d.max_speed());
    }
  }
  if (s.has_trigger) {
    require_finite("trigger rise", s.trigger_rise);
    require_finite("trigger fall", s.trigger_fall);
    in_range("trigger rise", s.trigger_rise);
    in_range("trigger fall", s.trigger_fall);
    if (s.trigger_fall - s.trigger_rise < d.min_pulse_width)
      throw InvalidArgument("trigger pulse width", s.trigger_fall - s.trigger_rise,
                            "must be >= min_pulse_width " + number(d.min_pulse_width) + " s");
  }
  for (const double rise : s.frame_rise) in_range("frame pulse rise", rise);
}

}  // namespace erfinv_stage
