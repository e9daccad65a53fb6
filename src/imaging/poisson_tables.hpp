// Exact Poisson draws for the means below kPoissonNormalMinMean (noise_model.hpp), by inversion
// of tabulated CDFs:
//   Poisson(m + f) = Poisson(m) + Binomial(Poisson(1), f),  m an integer, f in [0, 1)
// (a Poisson(1) count thinned with probability f is Poisson(f); independent Poisson counts add).
// The CDF of Poisson(m) is tabulated once per process for m = 0 .. kPoissonTableMeans - 1 over
// the counts of probability above 1e-20 (the rest weighs < 1e-17, below the 2^-53 resolution of
// the uniform), normalised to end at 1, with a guide table (Chen & Asau 1974): a draw is one
// uniform and ~2 comparisons. It replaces Boost's PTRS sampler, whose set-up per mean (a log and
// a sqrt) dominates when every pixel has its own mean (erfinv_bench_render prints both).
#pragma once

#include <random>

namespace erfinv_stage {

constexpr int kPoissonTableMeans = 1000;  // the tables cover means in [0, 1000)

// A count of Poisson(mean) for 0 <= mean < kPoissonTableMeans (a mean outside is clamped to it).
double poisson_table_count(double mean, std::mt19937_64& rng);

}  // namespace erfinv_stage
