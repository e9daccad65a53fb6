#include "erfinv_stage/monitor/capture_monitor.hpp"

#include <algorithm>
#include <array>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/psf_distance.hpp"
#include "erfinv_stage/monitor/psf_profile.hpp"
#include "erfinv_stage/monitor/trajectory_difference.hpp"
#include "number_text.hpp"

namespace erfinv_stage {

namespace {

constexpr std::size_t kRetiredIds = 8;
constexpr std::array<PsfSource, 3> kSources{PsfSource::Expected, PsfSource::Executed,
                                            PsfSource::Measured};

Curve position_curve(const std::vector<TrajectoryState>& s) {
  Curve c;
  c.x.reserve(s.size());
  c.y.reserve(s.size());
  for (const TrajectoryState& p : s) {
    c.x.push_back(p.t);
    c.y.push_back(p.x);
  }
  return c;
}

Curve speed_curve(const std::vector<TrajectoryState>& s) {
  Curve c = position_curve(s);
  for (std::size_t i = 0; i < s.size(); ++i) c.y[i] = s[i].v;
  return c;
}

void widen(Interval& range, const Curve& c) {
  if (c.empty()) return;
  const auto [lo, hi] = std::minmax_element(c.x.begin(), c.x.end());
  range.begin = std::isfinite(range.begin) ? std::min(range.begin, *lo) : *lo;
  range.end = std::isfinite(range.end) ? std::max(range.end, *hi) : *hi;
}

std::string us_text(double v) { return number_text(v) + " us"; }

// The PSF of the executed motion over its trigger edges, on the planned PSF's pixel grid.
Psf executed_psf(const MonitorTrajectory& executed, const Psf& planned) {
  return psf_from_samples(executed.samples, executed.exposure_start, executed.exposure_end, executed.x_eps,
                          planned.px_per_mm, planned.angle_deg, PsfSource::Executed);
}

}  // namespace

std::string psf_source_label(PsfSource source) {
  return source == PsfSource::Expected ? "planned" : to_string(source);
}

std::optional<PsfSource> psf_used(const MonitorReport& report) {
  auto named = [](const std::string& name) -> std::optional<PsfSource> {
    for (PsfSource s : kSources)
      if (name == to_string(s)) return s;
    return std::nullopt;
  };
  if (!report.psf_used.empty()) return named(report.psf_used);
  for (auto it = report.psf_sources.rbegin(); it != report.psf_sources.rend(); ++it) {
    if (it->rfind("fallback", 0) == 0) return PsfSource::Expected;
    if (const auto s = named(*it)) return s;
  }
  return std::nullopt;
}

bool CaptureMonitor::take(const std::string& id) {
  if (id == id_) {
    ++revision_;
    return true;
  }
  if (std::find(retired_.begin(), retired_.end(), id) != retired_.end()) return false;
  if (!id_.empty()) {
    retired_.push_back(id_);
    if (retired_.size() > kRetiredIds) retired_.pop_front();
  }
  id_ = id;
  trajectories_.clear();
  exposure_.reset();
  psfs_.clear();
  psf_note_.clear();
  lateness_.reset();
  report_.reset();
  ++revision_;
  return true;
}

bool CaptureMonitor::set_trajectory(Kind kind, MonitorTrajectory trajectory) {
  const auto& s = trajectory.samples;
  for (std::size_t i = 1; i < s.size(); ++i)
    if (!(s[i].t > s[i - 1].t))
      throw InvalidArgument("trajectory '" + trajectory.id + "' t[" + std::to_string(i) + "]", s[i].t,
                            "must be greater than t[" + std::to_string(i - 1) + "] = " + number(s[i - 1].t));
  if (!take(trajectory.id)) return false;
  trajectories_[kind] = std::move(trajectory);
  return true;
}

bool CaptureMonitor::set_exposure(MonitorExposure exposure) {
  if (!take(exposure.id)) return false;
  exposure_ = std::move(exposure);
  return true;
}

bool CaptureMonitor::set_psf(MonitorPsf psf) {
  psf_axis_profile(psf.psf);  // throws for a kernel the plot cannot lay out (no centre pixel)
  if (!take(psf.id)) return false;
  if (psf.fallback) {
    // The executed (or planned) PSF again: no curve of its own, only the reason.
    psf_note_ = "measured: not used, " + psf_source_label(psf.psf.source) + " kept (" +
                psf.fallback_reason + ")";
  } else {
    psfs_[psf.psf.source] = std::move(psf.psf);
  }
  return true;
}

bool CaptureMonitor::set_lateness(const std::string& id, LatenessSeries lateness) {
  if (lateness.lateness_us.size() != lateness.t.size())
    throw InvalidArgument("lateness_us size", static_cast<double>(lateness.lateness_us.size()),
                          "must equal the size of t (" + std::to_string(lateness.t.size()) + ")");
  if (!take(id)) return false;
  lateness_ = std::move(lateness);
  return true;
}

bool CaptureMonitor::set_report(MonitorReport report) {
  if (!take(report.id)) return false;
  report_ = std::move(report);
  return true;
}

MonitorPlots CaptureMonitor::plots() const {
  MonitorPlots p;
  p.capture_id = id_;
  const auto trajectory = [&](Kind k) -> const MonitorTrajectory* {
    const auto it = trajectories_.find(k);
    return it == trajectories_.end() ? nullptr : &it->second;
  };
  const MonitorTrajectory* planned = trajectory(Kind::kPlanned);
  const MonitorTrajectory* executed = trajectory(Kind::kExecuted);
  const MonitorTrajectory* measured = trajectory(Kind::kMeasured);

  // ---- 1. position, 2. speed ----
  PositionPlot& pos = p.position;
  SpeedPlot& speed = p.speed;
  if (planned) {
    pos.planned = position_curve(planned->samples);
    speed.planned = speed_curve(planned->samples);
    pos.window = speed.window = {planned->exposure_start, planned->exposure_end};
  }
  if (executed) {
    pos.executed = position_curve(executed->samples);
    speed.executed = speed_curve(executed->samples);
    if (planned)
      pos.error_um = planned->exact ? position_difference(executed->samples, *planned->exact, 1e3)
                                    : position_difference(executed->samples, planned->samples, 1e3);
  }
  if (measured) pos.measured = position_curve(measured->samples);
  // Trigger edges: the ExposureEvent on the capture's clock mapping, else the executed
  // trajectory's own (the same edges, plan time).
  double t_zero = NAN;
  for (const MonitorTrajectory* t : {executed, measured})
    if (t && std::isfinite(t->t_zero)) t_zero = t->t_zero;
  if (exposure_ && std::isfinite(t_zero)) {
    pos.trigger_edges = {exposure_->start - t_zero, exposure_->end - t_zero};
  } else if (executed && std::isfinite(executed->exposure_start)) {
    pos.trigger_edges = {executed->exposure_start, executed->exposure_end};
  }
  for (const Curve* c : {&pos.planned, &pos.executed, &pos.measured}) widen(p.t_range, *c);

  // ---- 3. lateness ----
  LatenessPlot& late = p.lateness;
  if (lateness_) {
    late.edges.x = lateness_->t;
    late.edges.y = lateness_->lateness_us;
    late.p50_us = lateness_->stats.p50_us;
    late.p99_us = lateness_->stats.p99_us;
    late.max_us = lateness_->stats.max_us;
    late.edge_count = lateness_->stats.edges;
    late.abort_us = lateness_->abort_lateness_us > 0 ? lateness_->abort_lateness_us : NAN;
    late.legend = std::to_string(late.edge_count) + " edges: p50 " + number_text(late.p50_us) +
                  ", p99 " + number_text(late.p99_us) + ", max " + us_text(late.max_us);
    late.abort_legend =
        std::isfinite(late.abort_us) ? "abort bound " + us_text(late.abort_us) : "no abort bound";
    widen(p.t_range, late.edges);
  }

  // ---- 4. PSFs ----
  std::map<PsfSource, Psf> psfs = psfs_;
  std::string note = psf_note_;
  bool executed_derived = false;
  const auto planned_psf = psfs.find(PsfSource::Expected);
  if (!psfs.count(PsfSource::Executed) && executed && planned_psf != psfs.end() &&
      std::isfinite(executed->exposure_start) && std::isfinite(executed->exposure_end) &&
      std::isfinite(executed->x_eps) && executed->samples.size() >= 2) {
    try {
      psfs[PsfSource::Executed] = executed_psf(*executed, planned_psf->second);
      executed_derived = true;
    } catch (const InvalidArgument& e) {  // e.g. trigger edges outside the samples
      note += (note.empty() ? "" : "; ") + std::string("executed PSF: ") + e.what();
    }
  }
  const std::optional<PsfSource> used = report_ ? psf_used(*report_) : std::nullopt;
  const int used_index = used ? static_cast<int>(*used) : -1;
  for (PsfSource s : kSources) {
    const auto it = psfs.find(s);
    if (it == psfs.end()) continue;
    PsfCurve c;
    c.source = s;
    c.profile = psf_axis_profile(it->second);
    c.used = static_cast<int>(s) == used_index;
    c.legend = psf_source_label(s) + (s == PsfSource::Executed && executed_derived ? " (from x(t))" : "") +
               (c.used ? " (used)" : "");
    std::string distances;
    for (PsfSource other : kSources) {
      if (other == s) break;  // each pair once: L1 to the sources listed before this one
      const auto o = psfs.find(other);
      if (o == psfs.end()) continue;
      distances += (distances.empty() ? "" : ", ") +
                   number_text(psf_l1_distance(it->second.kernel, o->second.kernel)) + " to " +
                   psf_source_label(other);
    }
    if (!distances.empty()) c.legend += ", L1 " + distances;
    p.psf.curves.push_back(std::move(c));
  }
  p.psf.note = note;

  // ---- the report's row ----
  if (report_) {
    const MonitorReport& r = *report_;
    ReportRow& row = p.report;
    row.present = true;
    row.success = r.success;
    row.message = r.message;
    const bool refined = std::isfinite(r.mse_restored_refined);
    std::string sources;
    for (const std::string& s : r.psf_sources) sources += (sources.empty() ? "" : " + ") + s;
    row.fields = {
        {"profile", r.profile},
        {"t_f", number_text(r.t_final, 4) + " s"},
        {"E", number_text(r.control_effort, 4) + " mm s^-1.5"},
        {"MSE blurred", number_text(r.mse_blurred)},
        {"MSE restored", number_text(refined ? r.mse_restored_refined : r.mse_restored_expected) +
                             (refined ? " (refined)" : " (expected)")},
        {"PSF", used ? psf_source_label(*used) + (sources.empty() ? "" : " [" + sources + "]")
                     : (sources.empty() ? std::string("-") : sources)},
    };
  }
  return p;
}

}  // namespace erfinv_stage
