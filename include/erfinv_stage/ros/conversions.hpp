// ROS message <-> core conversions shared by the nodelets (planner, stage driver, mock camera,
// motion estimator, deblur, coordinator). Add a function here when you need one; never write a
// second copy of one in a nodelet.
//
// The message erfinv_stage/StageLimitsMsg is the core struct erfinv_stage::StageLimits on the
// wire (the names differ so that both live in one namespace).
//
// Units: every message field is in the core's units (mm, s, mm/s, mm/s^2), except geometry
// for rviz/tf (nav_msgs/Path, markers, tf), which is in metres as ROS expects:
// ROS x [m] = stage x [mm] * kMetresPerMm, along +x of the stage_base frame.
#pragma once

#include <nav_msgs/Path.h>
#include <ros/time.h>

#include <string>
#include <vector>

#include "erfinv_stage/ros/messages.hpp"

#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/core/exposure_profile.hpp"
#include "erfinv_stage/core/exposure_window.hpp"
#include "erfinv_stage/core/profile_factory.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "erfinv_stage/core/resource_limits.hpp"
#include "erfinv_stage/core/trajectory.hpp"
#include "erfinv_stage/monitor/capture_monitor.hpp"
#include "erfinv_stage/motion/motion_estimate.hpp"
#include "erfinv_stage/timing/executed_motion.hpp"
#include "erfinv_stage/timing/lateness_series.hpp"
#include "erfinv_stage/timing/lateness_stats.hpp"
#include "erfinv_stage/timing/stage_driver.hpp"

namespace erfinv_stage {

constexpr double kMetresPerMm = 1e-3;

// ---- StageLimits ----
// Travel: the message cannot carry "no limit" comfortably from YAML or the command line, so
// travel_min == travel_max == 0 means "no travel limit" (core: -inf, +inf). Infinite values are
// also accepted as they are. A core limit with both ends infinite becomes (0, 0); an end that is
// infinite alone is sent as +-inf. v_max, a_max, j_max, v_min: 0 = no limit in both.
StageLimitsMsg to_msg(const StageLimits& limits);
// Throws InvalidArgument on NaN, negative v/a/j/v_min limits, v_min > v_max, or
// travel_min >= travel_max.
StageLimits from_msg(const StageLimitsMsg& msg);

// ---- CaptureSpec <-> CaptureRequest / ProfileSpec ----
// Straight field copies; the core validates (plan_capture / make_profile throw).
ProfileSpec to_profile_spec(const CaptureSpec& spec);
CaptureRequest to_request(const CaptureSpec& spec, const StageLimits& limits);
CaptureSpec to_msg(const CaptureRequest& request);

// ---- CapturePlan <-> StageTrajectory ----
// A planned move (kind KIND_PLANNED) sampled every sample_dt seconds (both end points
// included): t (the plan's own time base, t0 .. t_final), x, v, a; the exposure window (times and
// the exact window edges x_eps -+ gamma), t_center, t_final, delta, A, E (window and move), peaks,
// and the spec and limits it was planned from. header is left default (stamp 0 = not yet
// executed; the stage driver re-stamps it) except header.frame_id, left to the caller.
// Throws InvalidArgument when sample_dt is not positive or would give more than kMaxSamples.
constexpr std::size_t kMaxTrajectorySamples = limits::kMessageSamples;
StageTrajectory to_msg(const CapturePlan& plan, double sample_dt, const std::string& trajectory_id);
// The request a StageTrajectory was planned from (its spec + limits).
CaptureRequest to_request(const StageTrajectory& msg);
// The exact analytic plan a StageTrajectory was sampled from, rebuilt from its spec + limits:
// plan_capture(to_request(msg)). The one way every nodelet turns a trajectory message back into
// the plan it flies / fits / renders. It does not compare the samples with the plan (the stage
// driver checks them). Throws InvalidArgument when the spec or limits are bad.
CapturePlan plan_from_msg(const StageTrajectory& msg);

// The samples t, x, v, a of a StageTrajectory (empty v / a read as 0). Throws InvalidArgument
// when x is not the size of t, or v / a are neither empty nor that size; the values are not
// checked here (check_trajectory_samples in timing/capture_job.hpp does).
std::vector<TrajectoryState> samples_from_msg(const StageTrajectory& msg);
// A StageTrajectory from the wire, checked before anything uses it: the sizes (as
// samples_from_msg), at most kMaxTrajectorySamples samples, all finite, t strictly increasing,
// every time (t, exposure_start/end, t_center, t_final) within ros::Duration's range and, when
// header.stamp is set, header.stamp + t within ros::Time's (ros_time.hpp). Throws
// InvalidArgument naming the field, its value and the bound.
void validate_trajectory_msg(const StageTrajectory& msg);
// An ExposureEvent from the wire: end >= start, x_start and x_end finite. Throws InvalidArgument.
void validate_exposure_msg(const ExposureEvent& msg);

// Sets msg's t, x, v, a to the samples.
void set_samples(StageTrajectory& msg, const std::vector<TrajectoryState>& samples);

// The stage driver's KIND_EXECUTED trajectory of a commanded one: id, spec, limits, delta and
// amplitude from `commanded`, the rest from `executed`. header is left to the caller.
StageTrajectory to_msg(const ExecutedCapture& executed, const StageTrajectory& commanded);

// The trigger edges of an executed capture (executed.exposed) as an ExposureEvent: plan times
// on t_zero (the ROS time of plan time 0), the commanded positions at the edges.
ExposureEvent to_exposure_event(const ExecutedCapture& executed, const ros::Time& t_zero,
                                const std::string& frame, const std::string& trajectory_id);

// ---- the stage driver's job reports ----
TimingStats to_msg(const LatenessStats& stats, bool realtime);
LatenessStats from_msg(const TimingStats& msg);  // (realtime is not part of LatenessStats)
// success, message (the summary), final_position, timing, faults, drive_rule_violations;
// executed and exposure are left to the caller.
ExecuteTrajectoryResult to_msg(const JobReport& report);
ExecuteTrajectoryFeedback to_msg(const ExecutorProgress& progress);
// header and trajectory_id are left to the caller.
EdgeLateness to_msg(const LatenessSeries& series, bool realtime);
// A capture's ~lateness: lateness_series() of its execution, stamped and named as its
// executed trajectory (header, trajectory_id).
EdgeLateness to_lateness_msg(const JobReport& report, const StageTrajectory& executed,
                             std::size_t max_points, double abort_lateness_us);
// Throws InvalidArgument unless lateness_us is the size of t and edges_per_point >= 1.
LatenessSeries from_msg(const EdgeLateness& msg);

// ---- Psf <-> PSF ----
// header and trajectory_id are left to the caller (the message's stamp and id).
PSF to_msg(const Psf& psf);
// Throws InvalidArgument unless width * height == kernel.size() > 0, the source is known,
// px_per_mm > 0, and the kernel is finite, non-negative and sums to 1 (validate_psf).
Psf from_msg(const PSF& msg);
PsfSource psf_source_from_msg(uint8_t source);
uint8_t to_msg(PsfSource source);

// ---- the Capture Monitor's inputs (monitor/capture_monitor.hpp) ----
// Trajectory samples (samples_from_msg, its size checks), the exposure window (NaN when both
// ends are 0: none), t_zero = header.stamp (NaN when 0: a plan not yet flown), x_eps, and for
// a plan its exact move (plan_from_msg; none when the spec does not rebuild it).
MonitorTrajectory to_monitor(const StageTrajectory& msg);
CaptureMonitor::Kind monitor_kind(const StageTrajectory& msg);  // by msg.kind; throws when unknown
MonitorExposure to_monitor(const ExposureEvent& msg);
MonitorPsf to_monitor(const PSF& msg);  // from_msg(PSF)'s checks
MonitorReport to_monitor(const CaptureReport& msg);

// ---- nav_msgs/Path ----
// Positions x (mm) at times t (s, relative to stamp) -> poses along +x of `frame`, in metres,
// each stamped stamp + t, identity orientation. Throws InvalidArgument on a size mismatch,
// non-finite values, or a pose time outside ros::Time's range.
nav_msgs::Path to_path(const std::vector<double>& t, const std::vector<double>& x,
                       const std::string& frame, const ros::Time& stamp);

// ---- MotionEstimate -> StageTrajectory ----
// The motion measured over a commanded move's exposure (kind KIND_MEASURED): the estimate's
// samples t, x (v and a by central differences, one-sided at the ends), the exposure window, and
// the commanded message's header, id, spec, limits and figures, with t_center and t_final moved
// by the fitted latency and the peaks scaled by the fitted scale. Needs a fitted estimate with
// samples (InvalidArgument otherwise).
StageTrajectory to_measured_msg(const StageTrajectory& commanded, const MotionEstimate& estimate,
                                const ExposureWindow& window);

}  // namespace erfinv_stage
