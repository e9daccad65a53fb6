// The vectorised row kernels against plain double loops, at lengths that hit every block size
// of correlate_valid (192-wide AVX-512, 96 and 32-wide AVX2, 8-wide, scalar tail) and the
// seams between them: the RL unit tests use images too small to reach the wide blocks.
#include "row_correlation.hpp"
#include "lane_correlation.hpp"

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
  std::vector<float> s = random_row(n, 3);
  s[2] = 1e-7f;   // below the minimum scale: the value is kept
  s[41] = 0.f;    // in the scalar tail too
  for (bool nn : {true, false}) {
    update_scaled(d.data(), b.data(), s.data(), 1e-6f, n, nn, out.data());
    for (int i = 0; i < n; ++i) {
      const float v = s[i] > 1e-6f ? d[i] * b[i] / s[i] : d[i];
      EXPECT_EQ(out[i], nn ? std::max(v, 0.f) : v) << i;
    }
  }
}

// Interleaved lanes and strided strips, folded (symmetric, odd k) and tap by tap, at lengths
// around the 8- and 12-output blocks; every lane against its own double loop.
TEST(LaneCorrelation, MatchesDoubleLoopPerLaneFoldedAndPlain) {
  for (int k : {1, 3, 4, 9, 49}) {
    for (bool symmetric : {true, false}) {
      std::vector<float> a = random_row(k, 3 + k);
      if (symmetric)
        for (int m = 0; m < k / 2; ++m) a[k - 1 - m] = a[m];
      EXPECT_EQ(folds(a.data(), k), symmetric && k % 2 == 1 && k >= 3) << k;
      for (int n : {1, 7, 8, 9, 12, 13, 25, 100}) {
        for (std::size_t step : {std::size_t(kLanes), std::size_t(kLanes + 5)}) {
          const std::vector<float> x = random_row(static_cast<int>((n + k - 1) * step), n + k);
          std::vector<float> y(n * step, -7.f);
          correlate_lanes(x.data(), step, n, a.data(), k, y.data(), step);
          for (int i = 0; i < n; ++i)
            for (int l = 0; l < kLanes; ++l) {
              double s = 0;
              for (int m = 0; m < k; ++m) s += static_cast<double>(a[m]) * x[(i + m) * step + l];
              ASSERT_NEAR(y[i * step + l], s, 1e-5 * (1 + std::abs(s)))
                  << "k " << k << " n " << n << " i " << i << " lane " << l << " step " << step;
            }
          for (std::size_t t = kLanes; t < step; ++t) ASSERT_EQ(y[t], -7.f) << "gap overwritten";
        }
      }
    }
  }
}

TEST(LaneCorrelation, InterleaveRoundTripsAndZeroesPadLanes) {
  // A partial group (one by one) and whole groups of 16 rows at lengths that hit the 16 x 16
  // block transposes, their seams and the tail.
  for (int rows : {3, kLanes})
    for (int n : {5, 16, 17, 47, 48}) {
      std::vector<std::vector<float>> src(rows);
      const float* in[kLanes];
      for (int r = 0; r < rows; ++r) src[r] = random_row(n, 40 + r), in[r] = src[r].data();
      std::vector<float> lanes(n * kLanes, 9.f);
      interleave_rows(in, rows, n, lanes.data());
      for (int j = 0; j < n; ++j)
        for (int l = 0; l < kLanes; ++l)
          ASSERT_EQ(lanes[j * kLanes + l], l < rows ? src[l][j] : 0.f)
              << "rows " << rows << " n " << n << " pixel " << j << " lane " << l;
      std::vector<std::vector<float>> back(rows, std::vector<float>(n));
      float* out[kLanes];
      for (int r = 0; r < rows; ++r) out[r] = back[r].data();
      deinterleave_rows(lanes.data(), rows, n, out);
      for (int r = 0; r < rows; ++r) ASSERT_EQ(back[r], src[r]) << "rows " << rows << " n " << n;
    }
}
