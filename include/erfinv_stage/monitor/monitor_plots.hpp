// What the Capture Monitor draws: the four plots of one capture as series in plot units, with
// their legends, and the report's row. Built by CaptureMonitor::plots() (capture_monitor.hpp),
// drawn by monitor_view/ (the rviz panel and erfinv_capture --plots). Times are plan time, s
// (the samples' time base of every StageTrajectory of a capture).
#pragma once

#include <cmath>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "erfinv_stage/core/psf.hpp"

namespace erfinv_stage {

struct Curve {
  std::vector<double> x, y;
  bool empty() const { return x.empty(); }
};

struct Interval {
  double begin = NAN, end = NAN;
  bool valid() const { return std::isfinite(begin) && std::isfinite(end) && end >= begin; }
};

// 1. x(t) planned / executed / measured [mm], the planned exposure window shaded, the trigger
// edges marked; below it executed - planned [um].
struct PositionPlot {
  Curve planned, executed, measured;
  Curve error_um;                      // executed - planned at the executed samples
  Interval window;                     // the plan's exposure window, s
  std::vector<double> trigger_edges;   // s, the trigger's actual rise and fall
};

// 2. v(t) planned / executed [mm/s].
struct SpeedPlot {
  Curve planned, executed;
  Interval window;
};

// 3. Lateness of each executed edge [us] against plan time, the statistics and the abort bound.
struct LatenessPlot {
  Curve edges;                    // t [s], lateness [us] (decimated by the driver: spikes kept)
  double p50_us = NAN, p99_us = NAN, max_us = NAN;
  double abort_us = NAN;          // NaN: no bound (the driver never aborts)
  std::size_t edge_count = 0;     // edges played (before decimation)
  std::string legend;             // "38405 edges: p50 36, p99 1420, max 2400 us"
  std::string abort_legend;       // "abort bound 20000 us" or "no abort bound"
};

// 4. The PSFs along the motion, one axis [px from the window centre x_eps], the one the
// restoration used marked, the L1 distances between them in the legends.
struct PsfCurve {
  PsfSource source = PsfSource::Expected;
  Curve profile;                  // px, share of the exposure per px (sums to 1)
  bool used = false;
  std::string legend;             // "measured (used), L1 0.031 to planned"
};
struct PsfPlot {
  std::vector<PsfCurve> curves;   // planned, executed, measured: those that came
  std::string note;               // e.g. "measured: fallback to planned (too few frames)"
};

// The CaptureReport's numbers, label and value, in the order shown.
struct ReportRow {
  bool present = false;
  bool success = false;
  std::string message;
  std::vector<std::pair<std::string, std::string>> fields;
};

struct MonitorPlots {
  std::string capture_id;          // trajectory id; empty before the first input
  Interval t_range;                // the time plots' common axis, s
  PositionPlot position;
  SpeedPlot speed;
  LatenessPlot lateness;
  PsfPlot psf;
  ReportRow report;
};

// The name a plot shows for a PSF source: planned (expected), executed, measured.
std::string psf_source_label(PsfSource source);

}  // namespace erfinv_stage
