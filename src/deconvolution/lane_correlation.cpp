#include "lane_correlation.hpp"

#include <cstring>

namespace erfinv_stage {
namespace {

typedef float vf16 __attribute__((vector_size(64)));

// A macro, not a function returning vf16: that would change the ABI between the clones.
#define ERFINV_LOAD(p)                                  \
  ({                                                    \
    vf16 v_;                                            \
    std::memcpy(&v_, (p), sizeof v_);                   \
    v_;                                                 \
  })
__attribute__((always_inline)) inline void store(float* p, const vf16& v) { std::memcpy(p, &v, sizeof v); }

// R outputs of a symmetric kernel. lo[r] = x_{i+r+m} and hi[r] = x_{i+r+k-1-m} move one
// element per tap pair through the registers: 2 loads, R adds and R multiply-adds per pair.
template <int R>
__attribute__((always_inline)) inline void folded_block(const float* x, std::size_t xs, const float* a, int k, float* y,
                         std::size_t ys) {
  const int c = (k - 1) / 2;
  vf16 s[R], lo[R], hi[R];
  const float ac = a[c];
#pragma GCC unroll 16
  for (int r = 0; r < R; ++r) {
    s[r] = ac * ERFINV_LOAD(x + (r + c) * xs);
    lo[r] = ERFINV_LOAD(x + r * xs);
    hi[r] = ERFINV_LOAD(x + (r + k - 1) * xs);
  }
  for (int m = 0; m < c; ++m) {
    const float am = a[m];
#pragma GCC unroll 16
    for (int r = 0; r < R; ++r) s[r] += am * (lo[r] + hi[r]);
    if (m + 1 == c) break;
#pragma GCC unroll 16
    for (int r = 0; r + 1 < R; ++r) lo[r] = lo[r + 1];
    lo[R - 1] = ERFINV_LOAD(x + (R + m) * xs);
#pragma GCC unroll 16
    for (int r = R - 1; r > 0; --r) hi[r] = hi[r - 1];
    hi[0] = ERFINV_LOAD(x + (k - 2 - m) * xs);
  }
#pragma GCC unroll 16
  for (int r = 0; r < R; ++r) store(y + r * ys, s[r]);
}

// R outputs, tap by tap (any kernel), each tap a vector load per output.
template <int R>
__attribute__((always_inline)) inline void plain_block(const float* x, std::size_t xs, const float* a, int k, float* y,
                        std::size_t ys) {
  vf16 s[R] = {};
  for (int m = 0; m < k; ++m) {
    const float am = a[m];
#pragma GCC unroll 16
    for (int r = 0; r < R; ++r) s[r] += am * ERFINV_LOAD(x + (r + m) * xs);
  }
#pragma GCC unroll 16
  for (int r = 0; r < R; ++r) store(y + r * ys, s[r]);
}

}  // namespace

bool folds(const float* a, int k) {
  if (k % 2 == 0 || k < 3) return false;
  for (int m = 0; m < k / 2; ++m)
    if (a[m] != a[k - 1 - m]) return false;
  return true;
}

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif
void correlate_lanes(const float* x, std::size_t xs, int n_out, const float* a, int k, float* y,
                     std::size_t ys) {
  int i = 0;
  if (folds(a, k)) {
    for (; i + 8 <= n_out; i += 8) folded_block<8>(x + i * xs, xs, a, k, y + i * ys, ys);
    for (; i < n_out; ++i) folded_block<1>(x + i * xs, xs, a, k, y + i * ys, ys);
    return;
  }
  for (; i + 12 <= n_out; i += 12) plain_block<12>(x + i * xs, xs, a, k, y + i * ys, ys);
  for (; i < n_out; ++i) plain_block<1>(x + i * xs, xs, a, k, y + i * ys, ys);
}

namespace {

// v[0..16) as a 16 x 16 matrix (v[i] its row i) transposed in place: four butterfly stages, each
// swapping one bit of the row index with the same bit of the column index by two-vector
// shuffles (one vpermt2ps each with AVX-512).
__attribute__((always_inline)) inline void transpose16(vf16 (&v)[16]) {
  typedef int vi16 __attribute__((vector_size(64)));
#define ERFINV_STAGE(B, LO, HI)                                             \
  _Pragma("GCC unroll 16")                                                  \
  for (int i = 0; i < 16; ++i) {                                            \
    if (i & (B)) continue;                                                  \
    const vf16 a = v[i], b = v[i | (B)];                                    \
    v[i] = __builtin_shuffle(a, b, (vi16)LO);                               \
    v[i | (B)] = __builtin_shuffle(a, b, (vi16)HI);                         \
  }
  // lo[j] = j's bit set ? b[j ^ B] : a[j];  hi[j] = j's bit set ? b[j] : a[j ^ B]
  ERFINV_STAGE(1, (vi16{0, 16, 2, 18, 4, 20, 6, 22, 8, 24, 10, 26, 12, 28, 14, 30}),
               (vi16{1, 17, 3, 19, 5, 21, 7, 23, 9, 25, 11, 27, 13, 29, 15, 31}))
  ERFINV_STAGE(2, (vi16{0, 1, 16, 17, 4, 5, 20, 21, 8, 9, 24, 25, 12, 13, 28, 29}),
               (vi16{2, 3, 18, 19, 6, 7, 22, 23, 10, 11, 26, 27, 14, 15, 30, 31}))
  ERFINV_STAGE(4, (vi16{0, 1, 2, 3, 16, 17, 18, 19, 8, 9, 10, 11, 24, 25, 26, 27}),
               (vi16{4, 5, 6, 7, 20, 21, 22, 23, 12, 13, 14, 15, 28, 29, 30, 31}))
  ERFINV_STAGE(8, (vi16{0, 1, 2, 3, 4, 5, 6, 7, 16, 17, 18, 19, 20, 21, 22, 23}),
               (vi16{8, 9, 10, 11, 12, 13, 14, 15, 24, 25, 26, 27, 28, 29, 30, 31}))
#undef ERFINV_STAGE
}

}  // namespace

// Whole groups go through 16 x 16 block transposes (the scalar copy was ~18 % of a 65 x 65
// separable run); a partial group and the last n % 16 pixels are copied one by one.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif
void interleave_rows(const float* const* src, int rows, int n, float* dst) {
  static_assert(kLanes == 16, "16 x 16 blocks");
  int j = 0;
  if (rows == kLanes) {
    for (; j + 16 <= n; j += 16) {
      vf16 v[16];
      for (int r = 0; r < 16; ++r) v[r] = ERFINV_LOAD(src[r] + j);
      transpose16(v);
      for (int c = 0; c < 16; ++c) store(dst + static_cast<std::size_t>(j + c) * kLanes, v[c]);
    }
  }
  for (; j < n; ++j) {
    float* d = dst + static_cast<std::size_t>(j) * kLanes;
    int r = 0;
    for (; r < rows; ++r) d[r] = src[r][j];
    for (; r < kLanes; ++r) d[r] = 0.f;
  }
}

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif
void deinterleave_rows(const float* src, int rows, int n, float* const* dst) {
  int j = 0;
  if (rows == kLanes) {
    for (; j + 16 <= n; j += 16) {
      vf16 v[16];
      for (int c = 0; c < 16; ++c) v[c] = ERFINV_LOAD(src + static_cast<std::size_t>(j + c) * kLanes);
      transpose16(v);
      for (int r = 0; r < 16; ++r) store(dst[r] + j, v[r]);
    }
  }
  for (; j < n; ++j)
    for (int r = 0; r < rows; ++r) dst[r][j] = src[static_cast<std::size_t>(j) * kLanes + r];
}

}  // namespace erfinv_stage
