#include "erfinv_stage/timing/servo_samples.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

namespace {

// Tick counts from time spans: a span that is k periods up to rounding is k periods.
constexpr double kTickRounding = 1e-9;

std::size_t ticks_in(double span, double period) {
  return static_cast<std::size_t>(std::max(0.0, std::ceil(span / period - kTickRounding)));
}

}  // namespace

void ServoSampling::validate() const {
  require_in_range("servo period", period, 1e-6, 1.0);
  require_in_range("servo position lead", position_lead, 0.0, 1.0);
  require_positive("max interpolation error (px)", max_interpolation_error_px);
  require_positive("px_per_mm", px_per_mm);
}

double interpolation_error_bound(double peak_accel, double period) {
  return std::fabs(peak_accel) * period * period / 8.0;
}

double max_servo_period(double peak_accel, double bound) {
  if (peak_accel == 0) return std::numeric_limits<double>::infinity();
  return std::sqrt(8.0 * bound / std::fabs(peak_accel));
}

void check_interpolation_error(double peak_accel, const ServoSampling& s) {
  s.validate();
  require_finite("plan peak acceleration", peak_accel);
  const double bound = s.max_interpolation_error();
  const double err = interpolation_error_bound(peak_accel, s.period);
  if (err <= bound * (1 + 1e-12)) return;
  // Whole microseconds, rounded down: a period a HAL thread can be given.
  const double t_max = std::floor(max_servo_period(peak_accel, bound) * 1e6) * 1e-6;
  throw InvalidArgument(
      "servo period", s.period,
      "its interpolation error a T^2/8 = " + number(err) + " mm (" + number(err * s.px_per_mm) +
          " px) at the plan's peak acceleration " + number(std::fabs(peak_accel)) +
          " mm/s^2 exceeds the bound " + number(bound) + " mm (" +
          number(s.max_interpolation_error_px) + " px at " + number(s.px_per_mm) +
          " px/mm); T <= " + number(t_max) + " s works",
      t_max);
}

ServoTimeline servo_timeline(const Trajectory& move, const ServoSampling& s,
                             const std::optional<ExposureWindow>& exposure,
                             const TriggerConfig& trigger) {
  s.validate();
  const double t_begin = move.t_begin(), t_end = move.t_end();
  require_finite("move start", t_begin);
  require_finite("move end", t_end);
  const double T = s.period;
  ServoTimeline tl;
  tl.period = T;
  tl.t_begin = t_begin;
  tl.has_trigger = trigger.enabled && exposure.has_value();
  std::size_t m = 0;
  if (tl.has_trigger) {
    const ExposureWindow& w = *exposure;
    require_in_range("exposure start", w.start, t_begin, t_end);
    require_in_range("exposure end", w.end, w.start, t_end);
    m = ticks_in(w.start - t_begin, T);
    tl.shift = std::clamp(static_cast<double>(m) * T - (w.start - t_begin), 0.0, T);
    if (tl.shift >= T) tl.shift = 0;  // a span of exactly m periods, rounded up
  }
  tl.ticks = ticks_in(t_end - (t_begin - tl.shift), T) + 1;
  if (tl.ticks > 100000000)
    throw InvalidArgument("servo ticks of the move", static_cast<double>(tl.ticks),
                          "must be <= 1e8 (a longer period, or a shorter move)");
  if (tl.has_trigger) {
    const double high = trigger.mode == TriggerConfig::Mode::kWidth ? exposure->end - exposure->start
                                                                    : trigger.pulse_width;
    tl.trigger_begin = m;
    tl.trigger_end = std::min(tl.ticks, m + std::max<std::size_t>(1, ticks_in(high, T)));
  }
  return tl;
}

std::vector<ServoSample> servo_samples(const Trajectory& move, const ServoTimeline& tl,
                                       const ServoSampling& s) {
  std::vector<ServoSample> out(tl.ticks);
  for (std::size_t k = 0; k < tl.ticks; ++k) {
    ServoSample& o = out[k];
    o.tick = k;
    o.t = tl.plan_time(k);
    o.x = move.state(o.t + s.position_lead).x;
    o.trigger = tl.has_trigger && k >= tl.trigger_begin && k < tl.trigger_end;
  }
  return out;
}

double max_chord_error(const Trajectory& move, const ServoTimeline& tl, const ServoSampling& s,
                       int per_interval) {
  require_in_range("chord evaluations per interval", per_interval, 2, 1 << 20);
  double worst = 0;
  for (std::size_t k = 0; k + 1 < tl.ticks; ++k) {
    const double ta = tl.plan_time(k) + s.position_lead;
    const double xa = move.state(ta).x, xb = move.state(ta + tl.period).x;
    for (int j = 1; j < per_interval; ++j) {
      const double f = static_cast<double>(j) / per_interval;
      const double x = move.state(ta + f * tl.period).x;
      worst = std::max(worst, std::fabs(x - (xa + f * (xb - xa))));
    }
  }
  return worst;
}

void write_servo_samples_csv(std::ostream& out, const std::vector<ServoSample>& samples, double t0) {
  out << "tick,t_s,x_mm,trigger\n";
  char line[128];
  for (const ServoSample& s : samples) {
    std::snprintf(line, sizeof line, "%zu,%.9f,%.9f,%d\n", s.tick, s.t - t0, s.x, s.trigger ? 1 : 0);
    out << line;
  }
}

void write_servo_samples_csv(const std::string& path, const std::vector<ServoSample>& samples, double t0) {
  std::ofstream f(path);
  if (!f) throw InvalidArgument("hal-samples file '" + path + "'", NAN, "cannot be opened for writing");
  write_servo_samples_csv(f, samples, t0);
  if (!f) throw InvalidArgument("hal-samples file '" + path + "'", NAN, "could not be written");
}

}  // namespace erfinv_stage
