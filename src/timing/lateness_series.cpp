#include "erfinv_stage/timing/lateness_series.hpp"

#include <algorithm>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

LatenessSeries lateness_series(const ExecutionResult& result, const PlanClock& clock,
                               std::size_t max_points, double abort_lateness_us) {
  if (max_points < 1)
    throw InvalidArgument("lateness max_points", static_cast<double>(max_points), "must be >= 1");
  require_non_negative("abort_lateness_us", abort_lateness_us);
  LatenessSeries s;
  s.stats = result.stats;
  s.abort_lateness_us = abort_lateness_us;
  // The idle levels set in the lead time (scheduled "now", before t_begin) are not the move's.
  std::vector<EdgeRecord> edges;
  edges.reserve(result.edges.size());
  for (const EdgeRecord& e : result.edges)
    if (e.stop_ramp || e.scheduled_ns >= clock.start_ns) edges.push_back(e);
  const std::size_t n = edges.size();
  const std::size_t all = result.edges.size();  // the runs' length counts every edge, as stats do
  s.edges_per_point = std::max<std::size_t>(1, (all + max_points - 1) / max_points);
  s.t.reserve(n / s.edges_per_point + 1);
  s.lateness_us.reserve(s.t.capacity());
  for (std::size_t begin = 0; begin < n; begin += s.edges_per_point) {
    const std::size_t end = std::min(n, begin + s.edges_per_point);
    std::size_t latest = begin;
    for (std::size_t i = begin + 1; i < end; ++i) {
      if (edges[i].actual_ns - edges[i].scheduled_ns > edges[latest].actual_ns - edges[latest].scheduled_ns)
        latest = i;
    }
    const EdgeRecord& e = edges[latest];
    s.t.push_back(clock.plan_time(e.scheduled_ns));
    s.lateness_us.push_back(std::max<std::int64_t>(0, e.actual_ns - e.scheduled_ns) * 1e-3);
  }
  return s;
}

}  // namespace erfinv_stage
