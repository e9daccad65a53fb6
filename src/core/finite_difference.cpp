#include "erfinv_stage/core/finite_difference.hpp"

#include <string>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

std::vector<double> finite_difference(const std::vector<double>& t, const std::vector<double>& y) {
  const std::size_t n = t.size();
  if (y.size() != n)
    throw InvalidArgument("finite difference y.size()", static_cast<double>(y.size()),
                          "must equal t.size() = " + std::to_string(n));
  for (std::size_t i = 1; i < n; ++i)
    if (!(t[i] > t[i - 1]))
      throw InvalidArgument("finite difference t[" + std::to_string(i) + "]", t[i],
                            "times must increase strictly (t[" + std::to_string(i - 1) +
                                "] = " + number(t[i - 1]) + ")");
  std::vector<double> d(n, 0.0);
  for (std::size_t i = 0; i < n && n > 1; ++i) {
    const std::size_t a = i > 0 ? i - 1 : 0, b = i + 1 < n ? i + 1 : n - 1;
    d[i] = (y[b] - y[a]) / (t[b] - t[a]);
  }
  return d;
}

}  // namespace erfinv_stage
