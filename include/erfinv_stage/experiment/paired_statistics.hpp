// Statistics over the images of an experiment: mean and sample standard deviation, and the
// paired two-sided Student t-test between two profiles evaluated on the same images (the
// experiment uses common random numbers, so the pairs share image and noise field).
#pragma once

#include <cstddef>
#include <vector>

namespace erfinv_stage {

struct SampleSummary {
  std::size_t n = 0;
  double mean = 0;  // NaN when n == 0
  double std = 0;   // sample standard deviation (n - 1); NaN when n < 2
};

SampleSummary summarize(const std::vector<double>& values);

struct PairedTTest {
  std::size_t n = 0;
  double mean_difference = 0;  // mean of a_i - b_i
  double std_difference = 0;   // sample standard deviation of a_i - b_i
  double t = 0;                // mean / (std / sqrt n); +-inf when every difference is equal
                               // and non-zero; NaN when all differences are 0
  double degrees_of_freedom = 0;  // n - 1
  double p_two_sided = 0;         // P(|T| >= |t|); 1 when all differences are 0
};

// Throws InvalidArgument when the samples differ in length, have fewer than 2 pairs, or hold
// a non-finite value. The p-value comes from Boost.Math's students_t distribution.
PairedTTest paired_t_test(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace erfinv_stage
