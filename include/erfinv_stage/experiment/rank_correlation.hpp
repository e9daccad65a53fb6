// Spearman's rank correlation: how well one quantity orders another (the predicted against the
// measured restoration error of the experiment's rows). Ties get their average rank.
#pragma once

#include <vector>

namespace erfinv_stage {

// Average ranks, 1 .. n, of the values (ties share the mean of their ranks).
std::vector<double> average_ranks(const std::vector<double>& values);

// Pearson's correlation of the average ranks (Boost.Math). Throws InvalidArgument when the
// lengths differ, fewer than 3 pairs are given, a value is not finite, or either side is
// constant (no order to compare).
double spearman_rank_correlation(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace erfinv_stage
