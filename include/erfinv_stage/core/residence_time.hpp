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

// Samples (t non-decreasing, x) are joined linearly; time in each bin of width bin_width starting
// at x_min (x_min = the smallest position when NaN; else it must be <= it). The bins extend up to
// the largest position. Each sample interval is split exactly across the bins it crosses; a rest
// (equal positions) puts all its time in one bin. Bin k is [x_min + k w, x_min + (k+1) w); a
// point on the last edge belongs to the last bin. Throws InvalidArgument on bad samples.
ResidenceTime residence_time(const std::vector<double>& t, const std::vector<double>& x,
                             double bin_width, double x_min = std::numeric_limits<double>::quiet_NaN());

// The residence-time CDF of sampled motion: F(x) = time spent at positions <= x (right-
// continuous; a rest is a jump there). Exact for samples joined linearly; O(log n) per call.
class ResidenceCdf {
 public:
  // Same sample rules as residence_time().
  ResidenceCdf(const std::vector<double>& t, const std::vector<double>& x);
  double operator()(double x) const;
  double x_min() const { return knots_.front(); }
  double x_max() const { return knots_.back(); }
  double total() const { return at_knot_.back(); }

 private:
  std::vector<double> knots_;    // distinct sample positions, ascending
  std::vector<double> at_knot_;  // F at each knot
  std::vector<double> density_;  // s/mm on (knot_i, knot_{i+1})
};

// Throws InvalidArgument unless t and x are finite, of equal size >= 2 and t non-decreasing.
void validate_samples(const std::vector<double>& t, const std::vector<double>& x);

}  // namespace erfinv_stage
