// The Capture Monitor's data model: what one capture did against time, from the outputs of its
// stages (plan, stage driver, motion estimator, coordinator), kept and turned into the plots
// (monitor_plots.hpp). ROS-free and Qt-free: ros/capture_monitor_feed.hpp feeds it from the
// topics, monitor_view/ draws it.
//
// The executed PSF: the one a topic brings (source executed), else computed here from the
// executed trajectory over its trigger edges (core psf_from_samples, on the planned PSF's
// px_per_mm and angle, centred on x_eps), so the plan can be compared with what was flown.
//
// One capture at a time, named by its trajectory id: an input with a new id starts a new capture
// and drops the old one's data; inputs of a capture replaced before (a late measured PSF of the
// previous capture, say) are ignored. Every setter returns whether the input was taken, and
// throws InvalidArgument (taking nothing) for an input plots() could not draw: trajectory times
// that do not increase, a PSF kernel without a centre pixel, lateness sizes that differ.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "erfinv_stage/core/psf.hpp"
#include "erfinv_stage/core/trajectory.hpp"
#include "erfinv_stage/monitor/monitor_plots.hpp"
#include "erfinv_stage/timing/lateness_series.hpp"

namespace erfinv_stage {

// A StageTrajectory of the capture: samples on plan time and its exposure window (the plan's
// window; for the executed trajectory the trigger's actual edges).
struct MonitorTrajectory {
  std::string id;
  std::vector<TrajectoryState> samples;
  double exposure_start = NAN, exposure_end = NAN;  // s, plan time; NaN: none
  double t_zero = NAN;  // s, ROS time of plan time 0 (header.stamp); NaN: not flown yet
  double x_eps = NAN;   // mm, the spec's exposure position (the PSFs' centre)
  // The analytic move the samples come from (a plan rebuilt from its spec), for executed -
  // planned without interpolation error; null: the samples are all there is.
  std::shared_ptr<const Trajectory> exact;
};

// An ExposureEvent: the trigger's actual edges, ROS time, s.
struct MonitorExposure {
  std::string id;
  double start = NAN, end = NAN;
};

struct MonitorPsf {
  std::string id;
  Psf psf;                  // its source decides which curve it is
  bool fallback = false;    // a measured PSF was asked for and this is the expected one
  std::string fallback_reason;
};

// A CaptureReport's numbers.
struct MonitorReport {
  std::string id;
  bool success = false;
  std::string message;
  std::string profile;
  double t_final = NAN, control_effort = NAN;
  double mse_blurred = NAN, mse_restored_expected = NAN, mse_restored_refined = NAN;
  std::vector<std::string> psf_sources;  // e.g. expected, measured | expected, fallback: ...
  std::string psf_used;                  // the PSF the restoration used; empty: not reported
};

// The PSF the restoration used: report.psf_used when given, else read from psf_sources (its
// last entry that names a source; a "fallback: ..." entry means the expected PSF). None when
// neither says (no report yet, or a name this version does not know).
std::optional<PsfSource> psf_used(const MonitorReport& report);

class CaptureMonitor {
 public:
  enum class Kind { kPlanned, kExecuted, kMeasured };

  bool set_trajectory(Kind kind, MonitorTrajectory trajectory);
  bool set_exposure(MonitorExposure exposure);
  bool set_psf(MonitorPsf psf);
  bool set_lateness(const std::string& id, LatenessSeries lateness);
  bool set_report(MonitorReport report);

  const std::string& capture_id() const { return id_; }
  // Counts the inputs taken: a view redraws when it changed.
  std::uint64_t revision() const { return revision_; }
  MonitorPlots plots() const;

 private:
  bool take(const std::string& id);  // false: an old capture's input

  std::string id_;
  std::deque<std::string> retired_;  // the last few ids replaced
  std::uint64_t revision_ = 0;
  std::map<Kind, MonitorTrajectory> trajectories_;
  std::optional<MonitorExposure> exposure_;
  std::map<PsfSource, Psf> psfs_;
  std::string psf_note_;
  std::optional<LatenessSeries> lateness_;
  std::optional<MonitorReport> report_;
};

}  // namespace erfinv_stage
