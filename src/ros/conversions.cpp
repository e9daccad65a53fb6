#include "erfinv_stage/ros/conversions.hpp"
#include "erfinv_stage/core/profile_factory.hpp"

#include <cmath>
#include <limits>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/finite_difference.hpp"
#include "erfinv_stage/ros/ros_time.hpp"
#include "erfinv_stage/timing/capture_job.hpp"

namespace erfinv_stage {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

void require_not_nan(const std::string& name, double v) {
  if (std::isnan(v)) throw InvalidArgument(name, v, "must be a number");
}
}  // namespace

// ---- StageLimits ----

StageLimitsMsg to_msg(const StageLimits& limits) {
  StageLimitsMsg msg;
  const bool unbounded = std::isinf(limits.travel_min) && std::isinf(limits.travel_max);
  msg.travel_min = unbounded ? 0.0 : limits.travel_min;
  msg.travel_max = unbounded ? 0.0 : limits.travel_max;
  msg.v_max = limits.v_max;
  msg.a_max = limits.a_max;
  msg.j_max = limits.j_max;
  msg.v_min = limits.v_min;
  return msg;
}

StageLimits from_msg(const StageLimitsMsg& msg) {
  require_not_nan("limits.travel_min", msg.travel_min);
  require_not_nan("limits.travel_max", msg.travel_max);
  require_non_negative("limits.v_max", msg.v_max);
  require_non_negative("limits.a_max", msg.a_max);
  require_non_negative("limits.j_max", msg.j_max);
  require_non_negative("limits.v_min", msg.v_min);
  if (msg.v_max > 0 && msg.v_min > msg.v_max)
    throw InvalidArgument("limits.v_min", msg.v_min,
                          "must be <= limits.v_max = " + number(msg.v_max), msg.v_max);
  StageLimits limits;
  limits.v_max = msg.v_max;
  limits.a_max = msg.a_max;
  limits.j_max = msg.j_max;
  limits.v_min = msg.v_min;
  if (msg.travel_min == 0.0 && msg.travel_max == 0.0) {
    limits.travel_min = -kInf;
    limits.travel_max = kInf;
    return limits;
  }
  if (!(msg.travel_min < msg.travel_max))
    throw InvalidArgument("limits.travel_min", msg.travel_min,
                          "must be < limits.travel_max = " + number(msg.travel_max) +
                              " (both 0: no travel limit)");
  limits.travel_min = msg.travel_min;
  limits.travel_max = msg.travel_max;
  return limits;
}

// ---- CaptureSpec ----

namespace {
// The fields a CaptureSpec and a CaptureRequest share, listed once for both directions:
// f(message field, core field).
template <class Spec, class Request, class F>
void for_each_spec_field(Spec& spec, Request& request, F f) {
  f(spec.profile, request.profile.name);
  f(spec.tau, request.profile.tau);
  f(spec.gamma, request.profile.gamma);
  f(spec.entry_speed, request.profile.entry_speed);
  f(spec.delta, request.profile.delta);
  f(spec.rtd_table_y, request.profile.table_y);
  f(spec.rtd_table_value, request.profile.table_value);
  f(spec.x0, request.x0);
  f(spec.xf, request.xf);
  f(spec.x_eps, request.x_eps);
  f(spec.t0, request.t0);
  f(spec.paper_timing, request.paper_timing);
}
}  // namespace

ProfileSpec to_profile_spec(const CaptureSpec& spec) { return to_request(spec, {}).profile; }

CaptureRequest to_request(const CaptureSpec& spec, const StageLimits& limits) {
  CaptureRequest r;
  for_each_spec_field(spec, r, [](const auto& from, auto& to) { to = from; });
  r.limits = limits;
  return r;
}

CaptureSpec to_msg(const CaptureRequest& request) {
  CaptureSpec spec;
  for_each_spec_field(spec, request, [](auto& to, const auto& from) { to = from; });
  return spec;
}

// ---- StageTrajectory ----

StageTrajectory to_msg(const CapturePlan& plan, double sample_dt, const std::string& trajectory_id) {
  require_positive("sample_dt", sample_dt);
  const double duration = plan.move.t_end() - plan.move.t_begin();
  const double min_dt = duration / static_cast<double>(kMaxTrajectorySamples - 1);
  if (sample_dt < min_dt)
    throw InvalidArgument("sample_dt", sample_dt,
                          "gives more than " + std::to_string(kMaxTrajectorySamples) +
                              " samples for a " + number(duration) + " s move; must be >= " +
                              number(min_dt),
                          min_dt);

  StageTrajectory msg;
  msg.trajectory_id = trajectory_id;
  msg.kind = StageTrajectory::KIND_PLANNED;
  msg.spec = to_msg(plan.request);
  msg.limits = to_msg(plan.request.limits);

  set_samples(msg, plan.move.sample(sample_dt));

  msg.exposure_start = plan.exposure_start;
  msg.exposure_end = plan.exposure_end;
  // The window edges are exact by construction (x_eps -+ gamma); do not re-evaluate the move.
  msg.exposure_start_x = plan.request.x_eps - plan.request.profile.gamma;
  msg.exposure_end_x = plan.request.x_eps + plan.request.profile.gamma;
  if (plan.profile) {
    msg.exposure_start_x = plan.request.x_eps - plan.profile->gamma();
    msg.exposure_end_x = plan.request.x_eps + plan.profile->gamma();
    msg.delta = plan.profile->delta();
    msg.amplitude = plan.profile->amplitude();
  }
  msg.t_center = plan.t_center;
  msg.t_final = plan.t_final;
  msg.control_effort = plan.control_effort;
  msg.control_effort_move = plan.control_effort_move;
  msg.peak_speed = plan.peak_speed;
  msg.peak_accel = plan.peak_accel;
  return msg;
}

CaptureRequest to_request(const StageTrajectory& msg) {
  return to_request(msg.spec, from_msg(msg.limits));
}

CapturePlan plan_from_msg(const StageTrajectory& msg) { return plan_capture(to_request(msg)); }

std::vector<TrajectoryState> samples_from_msg(const StageTrajectory& msg) {
  const std::size_t n = msg.t.size();
  if (msg.x.size() != n)
    throw InvalidArgument("trajectory x size", static_cast<double>(msg.x.size()),
                          "must equal the size of t (" + std::to_string(n) + ")");
  for (const auto* arr : {&msg.v, &msg.a})
    if (!arr->empty() && arr->size() != n)
      throw InvalidArgument("trajectory v/a size", static_cast<double>(arr->size()),
                            "must be 0 or the size of t (" + std::to_string(n) + ")");
  std::vector<TrajectoryState> out(n);
  for (std::size_t i = 0; i < n; ++i)
    out[i] = {msg.t[i], msg.x[i], msg.v.empty() ? 0.0 : msg.v[i], msg.a.empty() ? 0.0 : msg.a[i]};
  return out;
}

void validate_trajectory_msg(const StageTrajectory& msg) {
  if (msg.t.size() > kMaxTrajectorySamples)
    throw InvalidArgument("trajectory samples", static_cast<double>(msg.t.size()),
                          "must be <= " + std::to_string(kMaxTrajectorySamples));
  check_trajectory_samples(samples_from_msg(msg), StageLimits{});  // finite, t increasing
  const std::pair<const char*, double> times[] = {
      {"trajectory t[0]", msg.t.front()},         {"trajectory t[last]", msg.t.back()},
      {"trajectory exposure_start", msg.exposure_start}, {"trajectory exposure_end", msg.exposure_end},
      {"trajectory t_center", msg.t_center},      {"trajectory t_final", msg.t_final}};
  for (const auto& [name, t] : times) {
    to_ros_duration(t, name);
    if (!msg.header.stamp.isZero()) ros_time_at(msg.header.stamp, t, name);
  }
  if (!(msg.exposure_end >= msg.exposure_start))
    throw InvalidArgument("trajectory exposure_end", msg.exposure_end,
                          "must be >= exposure_start = " + number(msg.exposure_start));
}

void validate_exposure_msg(const ExposureEvent& msg) {
  if (msg.end < msg.start)
    throw InvalidArgument("exposure end", msg.end.toSec(),
                          "must be >= start = " + number(msg.start.toSec()) + " s");
  require_finite("exposure x_start", msg.x_start);
  require_finite("exposure x_end", msg.x_end);
}

void set_samples(StageTrajectory& msg, const std::vector<TrajectoryState>& samples) {
  msg.t.resize(samples.size());
  msg.x.resize(samples.size());
  msg.v.resize(samples.size());
  msg.a.resize(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    msg.t[i] = samples[i].t;
    msg.x[i] = samples[i].x;
    msg.v[i] = samples[i].v;
    msg.a[i] = samples[i].a;
  }
}

StageTrajectory to_msg(const ExecutedCapture& executed, const StageTrajectory& commanded) {
  StageTrajectory ex;
  ex.trajectory_id = commanded.trajectory_id;
  ex.kind = StageTrajectory::KIND_EXECUTED;
  ex.spec = commanded.spec;
  ex.limits = commanded.limits;
  set_samples(ex, executed.samples);
  if (executed.exposed) {
    ex.exposure_start = executed.exposure_start;
    ex.exposure_end = executed.exposure_end;
    ex.exposure_start_x = executed.exposure_start_x;
    ex.exposure_end_x = executed.exposure_end_x;
  }
  ex.t_center = executed.t_center;
  ex.t_final = executed.t_final;
  ex.delta = commanded.delta;
  ex.amplitude = commanded.amplitude;
  return ex;
}

ExposureEvent to_exposure_event(const ExecutedCapture& executed, const ros::Time& t_zero,
                                const std::string& frame, const std::string& trajectory_id) {
  ExposureEvent ev;
  ev.header.stamp = ev.start = ros_time_at(t_zero, executed.exposure_start, "exposure start");
  ev.header.frame_id = frame;
  ev.trajectory_id = trajectory_id;
  ev.end = ros_time_at(t_zero, executed.exposure_end, "exposure end");
  ev.mid = ros_time_at(ev.start, seconds_between(ev.end, ev.start) / 2, "exposure mid");
  ev.x_start = executed.exposure_start_x;
  ev.x_end = executed.exposure_end_x;
  for (std::size_t k = 0; k < executed.frame_starts.size(); ++k) {
    ev.frame_starts.push_back(t_zero + ros::Duration(executed.frame_starts[k]));
    ev.frame_ends.push_back(t_zero + ros::Duration(executed.frame_ends[k]));
  }
  return ev;
}

// ---- the stage driver's job reports ----

TimingStats to_msg(const LatenessStats& stats, bool realtime) {
  TimingStats t;
  t.edges = static_cast<uint32_t>(stats.edges);
  t.p50_us = stats.p50_us;
  t.p99_us = stats.p99_us;
  t.max_us = stats.max_us;
  t.threshold_us = stats.threshold_us;
  t.over_threshold = static_cast<uint32_t>(stats.over_threshold);
  t.realtime = realtime;
  return t;
}

LatenessStats from_msg(const TimingStats& msg) {
  LatenessStats s;
  s.edges = msg.edges;
  s.p50_us = msg.p50_us;
  s.p99_us = msg.p99_us;
  s.max_us = msg.max_us;
  s.threshold_us = msg.threshold_us;
  s.over_threshold = msg.over_threshold;
  return s;
}

ExecuteTrajectoryResult to_msg(const JobReport& report) {
  ExecuteTrajectoryResult res;
  res.success = report.success;
  res.message = report.summary;
  res.final_position = report.final_position;
  res.timing = to_msg(report.execution.stats, report.execution.realtime.realtime());
  res.timing.aborted_late = report.execution.aborted;
  res.timing.abort_lateness_us = report.execution.abort_lateness_us;
  res.faults = report.faults;
  res.drive_rule_violations = static_cast<uint32_t>(report.drive_rule_violations);
  return res;
}

ExecuteTrajectoryFeedback to_msg(const ExecutorProgress& progress) {
  ExecuteTrajectoryFeedback fb;
  fb.progress = progress.fraction;
  fb.t = progress.t;
  fb.position = progress.position;
  fb.lateness_us = progress.lateness_us;
  return fb;
}

EdgeLateness to_msg(const LatenessSeries& series, bool realtime) {
  EdgeLateness msg;
  msg.t = series.t;
  msg.lateness_us.assign(series.lateness_us.begin(), series.lateness_us.end());
  msg.edges_per_point = static_cast<uint32_t>(series.edges_per_point);
  msg.timing = to_msg(series.stats, realtime);
  msg.abort_lateness_us = series.abort_lateness_us;
  return msg;
}

EdgeLateness to_lateness_msg(const JobReport& report, const StageTrajectory& executed,
                             std::size_t max_points, double abort_lateness_us) {
  EdgeLateness msg = to_msg(lateness_series(report.execution, report.clock, max_points, abort_lateness_us),
                            report.execution.realtime.realtime());
  msg.header = executed.header;
  msg.trajectory_id = executed.trajectory_id;
  return msg;
}

LatenessSeries from_msg(const EdgeLateness& msg) {
  if (msg.lateness_us.size() != msg.t.size())
    throw InvalidArgument("lateness.lateness_us size", static_cast<double>(msg.lateness_us.size()),
                          "must equal the size of t (" + std::to_string(msg.t.size()) + ")");
  if (msg.edges_per_point < 1)
    throw InvalidArgument("lateness.edges_per_point", msg.edges_per_point, "must be >= 1");
  LatenessSeries s;
  s.t = msg.t;
  s.lateness_us.assign(msg.lateness_us.begin(), msg.lateness_us.end());
  s.edges_per_point = msg.edges_per_point;
  s.stats = from_msg(msg.timing);
  s.abort_lateness_us = msg.abort_lateness_us;
  return s;
}

// ---- PSF ----

uint8_t to_msg(PsfSource source) {
  switch (source) {
    case PsfSource::Expected: return PSF::SOURCE_EXPECTED;
    case PsfSource::Executed: return PSF::SOURCE_EXECUTED;
    case PsfSource::Measured: return PSF::SOURCE_MEASURED;
  }
  return PSF::SOURCE_EXPECTED;
}

PsfSource psf_source_from_msg(uint8_t source) {
  switch (source) {
    case PSF::SOURCE_EXPECTED: return PsfSource::Expected;
    case PSF::SOURCE_EXECUTED: return PsfSource::Executed;
    case PSF::SOURCE_MEASURED: return PsfSource::Measured;
    default:
      throw InvalidArgument("psf.source", source,
                            "must be SOURCE_EXPECTED (0), SOURCE_EXECUTED (1) or SOURCE_MEASURED (2)");
  }
}

PSF to_msg(const Psf& psf) {
  PSF msg;
  msg.source = to_msg(psf.source);
  msg.px_per_mm = psf.px_per_mm;
  msg.angle_deg = psf.angle_deg;
  cv::Mat k;
  psf.kernel.convertTo(k, CV_32F);
  if (!k.isContinuous()) k = k.clone();
  msg.width = static_cast<uint32_t>(k.cols);
  msg.height = static_cast<uint32_t>(k.rows);
  const float* data = k.ptr<float>();
  msg.kernel.assign(data, data + k.total());
  return msg;
}

Psf from_msg(const PSF& msg) {
  const double n = static_cast<double>(msg.kernel.size());
  if (msg.width == 0 || msg.height == 0)
    throw InvalidArgument("psf.width * psf.height", static_cast<double>(msg.width) * msg.height,
                          "must be > 0");
  if (static_cast<double>(msg.width) * msg.height != n)
    throw InvalidArgument("psf.width * psf.height", static_cast<double>(msg.width) * msg.height,
                          "must equal the kernel length " + number(n));
  require_positive("psf.px_per_mm", msg.px_per_mm);
  require_finite("psf.angle_deg", msg.angle_deg);
  Psf psf;
  psf.source = psf_source_from_msg(msg.source);
  psf.px_per_mm = msg.px_per_mm;
  psf.angle_deg = msg.angle_deg;
  psf.kernel = cv::Mat(static_cast<int>(msg.height), static_cast<int>(msg.width), CV_32F,
                       const_cast<float*>(msg.kernel.data()))
                   .clone();
  validate_psf(psf.kernel);
  return psf;
}

// ---- the Capture Monitor's inputs ----

MonitorTrajectory to_monitor(const StageTrajectory& msg) {
  MonitorTrajectory t;
  t.id = msg.trajectory_id;
  t.samples = samples_from_msg(msg);
  if (msg.exposure_start != 0.0 || msg.exposure_end != 0.0) {
    t.exposure_start = msg.exposure_start;
    t.exposure_end = msg.exposure_end;
  }
  if (!msg.header.stamp.isZero()) t.t_zero = msg.header.stamp.toSec();
  t.x_eps = msg.spec.x_eps;
  if (msg.kind == StageTrajectory::KIND_PLANNED) {
    try {
      t.exact = std::make_shared<const Trajectory>(plan_from_msg(msg).move);
    } catch (const std::exception&) {  // a plan its spec does not rebuild: its samples still plot
    }
  }
  return t;
}

CaptureMonitor::Kind monitor_kind(const StageTrajectory& msg) {
  switch (msg.kind) {
    case StageTrajectory::KIND_PLANNED: return CaptureMonitor::Kind::kPlanned;
    case StageTrajectory::KIND_EXECUTED: return CaptureMonitor::Kind::kExecuted;
    case StageTrajectory::KIND_MEASURED: return CaptureMonitor::Kind::kMeasured;
    default:
      throw InvalidArgument("trajectory.kind", msg.kind,
                            "must be KIND_PLANNED (0), KIND_EXECUTED (1) or KIND_MEASURED (2)");
  }
}

MonitorExposure to_monitor(const ExposureEvent& msg) {
  return {msg.trajectory_id, msg.start.toSec(), msg.end.toSec()};
}

MonitorPsf to_monitor(const PSF& msg) {
  MonitorPsf p;
  p.id = msg.trajectory_id;
  p.psf = from_msg(msg);
  p.fallback = msg.fallback;
  p.fallback_reason = msg.fallback_reason;
  return p;
}

MonitorReport to_monitor(const CaptureReport& msg) {
  MonitorReport r;
  r.id = msg.trajectory_id;
  r.success = msg.success;
  r.message = msg.message;
  r.profile = msg.profile;
  r.t_final = msg.t_final;
  r.control_effort = msg.control_effort;
  r.mse_blurred = msg.mse_blurred;
  r.mse_restored_expected = msg.mse_restored_expected;
  r.mse_restored_refined = msg.mse_restored_refined;
  r.psf_sources = msg.psf_sources;
  r.psf_used = msg.psf_used;
  return r;
}

// ---- nav_msgs/Path ----

nav_msgs::Path to_path(const std::vector<double>& t, const std::vector<double>& x,
                       const std::string& frame, const ros::Time& stamp) {
  if (t.size() != x.size())
    throw InvalidArgument("path x.size()", static_cast<double>(x.size()),
                          "must equal t.size() = " + std::to_string(t.size()));
  nav_msgs::Path path;
  path.header.frame_id = frame;
  path.header.stamp = stamp;
  path.poses.resize(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    require_finite("path x", x[i]);
    geometry_msgs::PoseStamped& p = path.poses[i];
    p.header.frame_id = frame;
    p.header.stamp = ros_time_at(stamp, t[i], "path t");
    p.pose.position.x = x[i] * kMetresPerMm;
    p.pose.orientation.w = 1.0;
  }
  return path;
}

// ---- MotionEstimate ----

StageTrajectory to_measured_msg(const StageTrajectory& commanded, const MotionEstimate& est,
                                const ExposureWindow& window) {
  if (!est.fitted || est.t.empty() || est.t.size() != est.x.size())
    throw InvalidArgument("measured samples", static_cast<double>(est.t.size()),
                          "a measured trajectory needs a fitted estimate with as many x as t (" +
                              std::to_string(est.x.size()) + " x)");
  StageTrajectory m;
  m.header = commanded.header;
  m.trajectory_id = commanded.trajectory_id;
  m.kind = StageTrajectory::KIND_MEASURED;
  m.spec = commanded.spec;
  m.limits = commanded.limits;
  m.t = est.t;
  m.x = est.x;
  m.v = finite_difference(est.t, est.x);  // est.t is strictly increasing over the window
  m.a = finite_difference(est.t, m.v);
  m.exposure_start = window.start;
  m.exposure_end = window.end;
  m.exposure_start_x = est.x.front();
  m.exposure_end_x = est.x.back();
  m.t_center = commanded.t_center + est.fit.latency;
  m.t_final = commanded.t_final + est.fit.latency;
  m.delta = commanded.delta;
  m.amplitude = commanded.amplitude;
  m.control_effort = commanded.control_effort;
  m.control_effort_move = commanded.control_effort_move;
  m.peak_speed = commanded.peak_speed * est.fit.scale;
  m.peak_accel = commanded.peak_accel * est.fit.scale;
  return m;
}

}  // namespace erfinv_stage
