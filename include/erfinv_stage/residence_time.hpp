// Residence-time analysis of any sampled trajectory: time spent in each position bin.
// Revisits add up; rests become Dirac masses in their bin; non-monotone motion is handled.
#pragma once

#include <limits>
#include <vector>

namespace erfinv_stage {

struct ResidenceTime {
  double x_min = 0;          // mm, left edge of bin 0
  double bin_width = 0;      // mm
  std::vector<double> time;  // s per bin; sums to the analysed duration
  double total() const;
  double density(std::size_t bin) const { return time[bin] / bin_width; }  // s/mm
};

// Samples (t ascending, x) are joined linearly; time in each bin of width bin_width starting at
// x_min (x_min chosen from the data when NaN). Throws InvalidArgument on bad samples.
ResidenceTime residence_time(const std::vector<double>& t, const std::vector<double>& x,
                             double bin_width, double x_min = std::numeric_limits<double>::quiet_NaN());

}  // namespace erfinv_stage
