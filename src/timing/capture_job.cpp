#include "erfinv_stage/timing/capture_job.hpp"

#include <cmath>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

namespace {

// Relative slack on the stage's v_max / a_max: a plan planned at the limit must pass.
constexpr double kLimitRounding = 1e-9;

std::string at(std::size_t i) { return "[" + std::to_string(i) + "]"; }

}  // namespace

void check_trajectory_samples(const std::vector<TrajectoryState>& samples, const StageLimits& limits) {
  const std::size_t n = samples.size();
  if (n < 2) throw InvalidArgument("trajectory samples", static_cast<double>(n), "must be >= 2");
  for (std::size_t i = 0; i < n; ++i) {
    const TrajectoryState& s = samples[i];
    require_finite("trajectory t" + at(i), s.t);
    require_finite("trajectory x" + at(i), s.x);
    require_finite("trajectory v" + at(i), s.v);
    require_finite("trajectory a" + at(i), s.a);
    if (i > 0 && !(s.t > samples[i - 1].t))
      throw InvalidArgument("trajectory t" + at(i), s.t,
                            "times must increase strictly (t" + at(i - 1) + " = " +
                                number(samples[i - 1].t) + ")");
    require_in_range("trajectory x" + at(i) + " (soft travel limit)", s.x, limits.travel_min,
                     limits.travel_max);
  }
}

CaptureJob::CaptureJob(std::string id, CapturePlan plan, StepSchedule schedule)
    : StageJob(std::move(id), plan.move, std::move(schedule)), plan_(std::move(plan)) {}

std::shared_ptr<const CaptureJob> CaptureJob::make(std::string id,
                                                   const std::vector<TrajectoryState>& samples,
                                                   CapturePlan plan, const StageSetup& setup,
                                                   const CarriagePosition& carriage) {
  const StageLimits& L = setup.limits;
  require_drive_grid(setup, carriage);
  check_trajectory_samples(samples, L);
  if (!plan.executable)
    throw InvalidArgument("trajectory spec paper_timing", 1,
                          "is not executable (it starts and ends at speed v_e)");
  // The samples must be this plan: the driver flies the analytic plan, not the samples.
  const Trajectory& move = plan.move;
  const double dt_tol = 1e-9 * (1 + std::fabs(plan.t_final));
  if (samples.front().t < move.t_begin() - dt_tol || samples.back().t > move.t_end() + dt_tol)
    throw InvalidArgument("trajectory time span end", samples.back().t,
                          "must lie within the rebuilt plan's [" + number(move.t_begin()) + ", " +
                              number(move.t_end()) + "] s");
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const double x = move.state(samples[i].t).x;
    if (std::fabs(x - samples[i].x) > setup.sample_tolerance)
      throw InvalidArgument("trajectory x" + at(i), samples[i].x,
                            "disagrees with the plan rebuilt from its spec (" + number(x) +
                                " mm at t = " + number(samples[i].t) + " s; tolerance " +
                                number(setup.sample_tolerance) + " mm)");
  }
  // The stage's own limits, whatever the message's limits said.
  const double x0 = move.state(move.t_begin()).x;
  const double xf = move.state(move.t_end()).x;
  require_in_range("plan start x0 (soft travel limit)", x0, L.travel_min, L.travel_max);
  require_in_range("plan end xf (soft travel limit)", xf, L.travel_min, L.travel_max);
  require_move_duration("plan duration t_final - t0", move.t_end() - move.t_begin(), move, setup);
  if (L.v_max > 0)
    require_at_most("plan peak speed (stage v_max)", plan.peak_speed, L.v_max * (1 + kLimitRounding));
  if (L.a_max > 0)
    require_at_most("plan peak acceleration (stage a_max)", plan.peak_accel,
                    L.a_max * (1 + kLimitRounding));
  carriage.require_at("plan start x0", x0);
  StepSchedule schedule = build_step_schedule(
      move, setup.drive, carriage.home_position(), carriage.count(),
      ExposureWindow{plan.exposure_start, plan.exposure_end, plan.request.x_eps}, setup.trigger);
  return std::shared_ptr<const CaptureJob>(
      new CaptureJob(std::move(id), std::move(plan), std::move(schedule)));
}

}  // namespace erfinv_stage
