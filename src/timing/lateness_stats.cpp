#include "erfinv_stage/timing/lateness_stats.hpp"

#include <algorithm>
#include <cmath>

namespace erfinv_stage {

LatenessStats lateness_stats(std::vector<std::int64_t> late, double threshold_us) {
  LatenessStats s;
  s.threshold_us = threshold_us;
  s.edges = late.size();
  if (late.empty()) return s;
  for (auto& l : late) l = std::max<std::int64_t>(0, l);
  const auto rank = [&](double q) {
    const std::size_t k = static_cast<std::size_t>(
        std::min<double>(late.size() - 1, std::ceil(q * late.size()) - 1));
    std::nth_element(late.begin(), late.begin() + k, late.end());
    return late[k] * 1e-3;
  };
  s.p50_us = rank(0.50);
  s.p99_us = rank(0.99);
  s.max_us = *std::max_element(late.begin(), late.end()) * 1e-3;
  const std::int64_t thr = static_cast<std::int64_t>(threshold_us * 1e3);
  s.over_threshold = std::count_if(late.begin(), late.end(), [&](std::int64_t l) { return l > thr; });
  return s;
}

}  // namespace erfinv_stage
