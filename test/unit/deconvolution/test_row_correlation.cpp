// The vectorised row kernels against plain double loops, at lengths that hit every block size
// of correlate_valid (192-wide AVX-512, 96 and 32-wide AVX2, 8-wide, scalar tail) and the
// seams between them: the RL unit tests use images too small to reach the wide blocks.
#include "row_correlation.hpp"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace erfinv_stage;

namespace {

std::vector<float> random_row(int n, int seed) {
  std::vector<float> v(n);
  cv::RNG rng(seed);
  for (float& x : v) x = rng.uniform(0.f, 1.f);
  return v;
}

}  // namespace

TEST(RowCorrelation, ValidCorrelationMatchesDoubleLoopAtEveryBlockSeam) {
  for (int k : {1, 4, 49}) {
    const std::vector<float> a = random_row(k, 7 + k);
    for (int n : {1, 7, 8, 9, 31, 32, 95, 96, 97, 191, 192, 193, 300, 385, 1936}) {
      const std::vector<float> x = random_row(n + k - 1, n);
      std::vector<float> y(n, -1.f);
      correlate_valid(x.data(), n, a.data(), k, y.data());
      for (int i = 0; i < n; ++i) {
        double s = 0;
        for (int m = 0; m < k; ++m) s += static_cast<double>(a[m]) * x[i + m];
        ASSERT_NEAR(y[i], s, 1e-5 * (1 + std::abs(s))) << "k " << k << " n " << n << " i " << i;
      }
    }
  }
}

TEST(RowCorrelation, PointwiseKernelsMatchScalarFormulas) {
  const int n = 43;  // 5 vectors + a tail of 3
  std::vector<float> d = random_row(n, 1), b = random_row(n, 2), out(n);
  b[5] = -2.f;  // y * b < 0: clamped only when non-negative
  divide_offset(d.data(), b.data(), 0.25f, 1e-12f, n, out.data());
  for (int i = 0; i < n; ++i) EXPECT_EQ(out[i], d[i] / (b[i] + 0.25f + 1e-12f)) << i;
  multiply_clamped(d.data(), b.data(), n, true, out.data());
  for (int i = 0; i < n; ++i) EXPECT_EQ(out[i], std::max(d[i] * b[i], 0.f)) << i;
  multiply_clamped(d.data(), b.data(), n, false, out.data());
  for (int i = 0; i < n; ++i) EXPECT_EQ(out[i], d[i] * b[i]) << i;
  offset_clamped(b.data(), 0.5f, n, true, out.data());
  for (int i = 0; i < n; ++i) EXPECT_EQ(out[i], std::max(b[i] + 0.5f, 0.f)) << i;
  offset_clamped(b.data(), 0.5f, n, false, out.data());
  EXPECT_EQ(out[5], -1.5f);
}
