// Correlation of vectors of kLanes floats: y_i = sum_m a[m] x_{i+m}, i < n_out, where each
// x_i / y_i is kLanes consecutive floats (kLanes image rows interleaved lane by lane, or a strip
// of kLanes adjacent columns of an image). The lanes never mix, so each lane is a 1-D valid
// correlation, and every load is a whole vector: none straddles a cache line the way the
// shifted loads of a row-major correlation do (those, not the multiply-adds, bound it here).
// A symmetric kernel (a[m] == a[k-1-m], odd k: the erfinv, linear and Gaussian PSFs) is folded,
// a[m] (x_{i+m} + x_{i+k-1-m}): half the multiply-adds, the adds go to the separate FP-add
// pipes, and the two operands are shifted through registers so each tap pair loads 2 vectors
// for 8 outputs. Measured on the 2-core Zen 5 VM: 37 (row-major) -> 95 G lane-taps/s.
#pragma once

#include <cstddef>

namespace erfinv_stage {

constexpr int kLanes = 16;

// True when a (k taps) reads the same backwards and k is odd: correlate_lanes folds it.
bool folds(const float* a, int k);

// x_i at x + i * x_step floats (i < n_out + k - 1), y_i at y + i * y_step. The folded sum rounds
// differently from the tap-by-tap one (both within float rounding of the exact sum).
void correlate_lanes(const float* x, std::size_t x_step, int n_out, const float* a, int k,
                     float* y, std::size_t y_step);

// dst (n x kLanes, interleaved) from `rows` rows src[r] (n floats each); lanes >= rows get 0.
void interleave_rows(const float* const* src, int rows, int n, float* dst);
// The inverse for the first `rows` lanes.
void deinterleave_rows(const float* src, int rows, int n, float* const* dst);

}  // namespace erfinv_stage
