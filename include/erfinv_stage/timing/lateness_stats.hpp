// Lateness statistics of executed edges against their absolute deadlines.
#pragma once

#include <cstdint>
#include <vector>

namespace erfinv_stage {

struct LatenessStats {
  std::uint64_t edges = 0;
  double p50_us = 0, p99_us = 0, max_us = 0;
  double threshold_us = 0;
  std::uint64_t over_threshold = 0;
};

// Percentiles by nearest rank. Early edges (negative lateness, only possible when a clock wakes
// early) count as 0.
LatenessStats lateness_stats(std::vector<std::int64_t> lateness_ns, double threshold_us);

}  // namespace erfinv_stage
