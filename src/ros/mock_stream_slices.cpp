#include "erfinv_stage/ros/mock_stream_slices.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/ros/ros_time.hpp"
#include "recent_entries.hpp"

namespace erfinv_stage {

MockStreamSlices::MockStreamSlices(const CaptureRenderSettings& settings, StreamMode mode,
                                   std::size_t capacity)
    : s_(settings), mode_(mode), capacity_(capacity ? capacity : 1) {}

MockStreamSlices::Entry& MockStreamSlices::entry(const std::string& id) {
  return recent_entry(entries_, order_, capacity_, id);
}

std::string MockStreamSlices::first_slice(Entry& e, const StageTrajectory& slice) const {
  if (mode_ != StreamMode::SecondCamera) return "stream_mode " + to_string(mode_);
  if (!s_.stream_enabled) return "no stream";
  if (s_.stream_span != StreamSpan::Window) return "stream_span " + to_string(s_.stream_span);
  if (!(slice.exposure_end > slice.exposure_start)) return "the slice has no exposure window";
  if (!std::isfinite(slice.spec.x_eps)) return "the slice's x_eps is not finite";
  e.stamp = slice.header.stamp;
  e.x_eps = slice.spec.x_eps;
  e.exposure_start = slice.exposure_start;
  e.exposure_end = slice.exposure_end;
  e.grid = stream_grid(s_, slice.t.front(), std::numeric_limits<double>::infinity(),
                       slice.exposure_start, slice.exposure_end);
  if (e.grid.count == 0) return "no stream frame in the window";
  if (slice.t.front() > e.grid.time(0) - s_.stream_exposure / 2)
    return "the first slice starts at t = " + number(slice.t.front()) +
           " s, after the first frame's exposure start " +
           number(e.grid.time(0) - s_.stream_exposure / 2) + " s";
  return "";
}

std::string MockStreamSlices::joins(const Entry& e, const StageTrajectory& slice) const {
  if (slice.header.stamp != e.stamp)
    return "a slice's header.stamp moved by " + number(seconds_between(slice.header.stamp, e.stamp)) + " s";
  if (slice.spec.x_eps != e.x_eps) return "a slice's x_eps changed to " + number(slice.spec.x_eps) + " mm";
  if (slice.exposure_start != e.exposure_start || slice.exposure_end != e.exposure_end)
    return "a slice's exposure window changed to [" + number(slice.exposure_start) + ", " +
           number(slice.exposure_end) + "] s";
  if (slice.t.front() != e.t.back() || slice.x.front() != e.x.back())
    return "gap: a slice starts at t = " + number(slice.t.front()) + " s, x = " +
           number(slice.x.front()) + " mm, the previous ended at t = " + number(e.t.back()) +
           " s, x = " + number(e.x.back()) + " mm";
  return "";
}

std::shared_ptr<const SampledMotion> MockStreamSlices::covering(const Entry& e, double t0, double t1) const {
  auto lo = std::upper_bound(e.t.begin(), e.t.end(), t0);
  if (lo != e.t.begin()) --lo;
  auto hi = std::lower_bound(e.t.begin(), e.t.end(), t1);
  if (hi == e.t.end()) --hi;
  if (hi == lo) ++hi;  // two samples at least (the slices have them)
  const auto i = lo - e.t.begin(), j = hi - e.t.begin() + 1;
  return std::make_shared<const SampledMotion>(std::vector<double>(e.t.begin() + i, e.t.begin() + j),
                                               std::vector<double>(e.x.begin() + i, e.x.begin() + j));
}

std::optional<StreamBatch> MockStreamSlices::add_slice(const StageTrajectory& slice, std::string* stopped) {
  if (slice.t.empty() || slice.x.size() != slice.t.size()) return std::nullopt;
  Entry& e = entry(slice.trajectory_id);
  if (e.closed || e.abandoned || !e.stopped.empty()) return std::nullopt;
  const bool first = e.t.empty();
  const std::string why = first ? first_slice(e, slice) : joins(e, slice);
  if (!why.empty()) {
    e.stopped = why;
    if (stopped) *stopped = why;
    return std::nullopt;
  }
  const std::size_t skip = first ? 0 : 1;  // the repeated sample
  e.t.insert(e.t.end(), slice.t.begin() + skip, slice.t.end());
  e.x.insert(e.x.end(), slice.x.begin() + skip, slice.x.end());
  const double half = s_.stream_exposure / 2, covered = e.t.back();
  std::size_t end = e.next;
  while (end < e.grid.count && e.grid.time(end) + half <= covered) ++end;
  if (!first && (end == e.next || e.t.size() < 2)) return std::nullopt;
  if (e.t.size() < 2) end = e.next;  // the first slice, one sample: no frame yet, only the scene
  StreamBatch b;
  b.trajectory_id = slice.trajectory_id;
  b.stamp = e.stamp;
  b.x_ref = e.x_eps;
  b.grid = e.grid;
  b.begin = e.next;
  b.end = end;
  if (end > b.begin) b.motion = covering(e, e.grid.time(b.begin) - half, e.grid.time(end - 1) + half);
  b.complete = end == e.grid.count;
  e.next = end;
  return b;
}

StreamRest MockStreamSlices::close(const StageTrajectory& whole) {
  StreamRest r;
  const auto it = entries_.find(whole.trajectory_id);
  if (it == entries_.end()) return r;
  Entry& e = it->second;
  e.closed = true;
  if (e.next == 0 && !e.abandoned) return r;  // nothing out from slices: the stream as before
  r.from_slices = true;
  StreamBatch& b = r.batch;
  b.trajectory_id = whole.trajectory_id;
  b.stamp = e.stamp;
  b.x_ref = e.x_eps;
  b.begin = b.end = e.next;
  b.after_move = true;
  b.complete = e.next < e.grid.count && !e.abandoned;  // else the slices completed it (or it failed)
  // The whole motion on the slices' time base (the same one, unless the stamp moved).
  const double shift = seconds_between(whole.header.stamp, e.stamp);
  std::vector<double> t(whole.t);
  for (double& ti : t) ti += shift;
  if (shift != 0.0) r.mismatch = "the whole motion's stamp is " + number(shift) + " s after the slices'";
  const auto j0 = static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), e.t.front()) - t.begin());
  for (std::size_t i = 0; i < e.t.size() && r.mismatch.empty(); ++i)
    if (j0 + i >= t.size() || t[j0 + i] != e.t[i] || whole.x[j0 + i] != e.x[i])
      r.mismatch = "the whole motion differs from the slices at t = " + number(e.t[i]) + " s";
  if (e.abandoned || t.size() < 2) return r;
  b.grid = e.grid.clipped(t.back());
  b.end = std::max(b.begin, b.grid.count);
  if (b.end > b.begin) b.motion = std::make_shared<const SampledMotion>(std::move(t), whole.x);
  e.next = b.end;
  return r;
}

void MockStreamSlices::abandon(const std::string& trajectory_id) { entry(trajectory_id).abandoned = true; }

std::size_t MockStreamSlices::handed_out(const std::string& trajectory_id) const {
  const auto it = entries_.find(trajectory_id);
  return it == entries_.end() ? 0 : it->second.next;
}

}  // namespace erfinv_stage
