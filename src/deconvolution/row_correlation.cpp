#include "row_correlation.hpp"

#include <algorithm>
#include <cstring>

namespace erfinv_stage {

namespace {
// 8 floats; GCC lowers this to AVX registers in the AVX2 clone and to SSE pairs otherwise.
typedef float vf8 __attribute__((vector_size(32)));
}  // namespace

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define ERFINV_HAVE_AVX512_PATH 1
typedef float vf16 __attribute__((vector_size(64)));

// 192 outputs per block in 12 AVX-512 accumulators: half the instructions of the AVX2 block.
// Returns how many leading outputs it computed (whole blocks only); same tap order.
__attribute__((target("avx512f,fma"))) int correlate_valid_avx512(const float* x, int n_out,
                                                                   const float* a, int k,
                                                                   float* y) {
  int i = 0;
  for (; i + 192 <= n_out; i += 192) {
    vf16 s0 = {}, s1 = {}, s2 = {}, s3 = {}, s4 = {}, s5 = {}, s6 = {}, s7 = {}, s8 = {},
         s9 = {}, s10 = {}, s11 = {};
    const float* xp = x + i;
    for (int m = 0; m < k; ++m) {
      const float am = a[m];
      const float* p = xp + m;
      vf16 v;
#define ERFINV_TAP(S, OFF)            \
  std::memcpy(&v, p + (OFF), 64);     \
  S += am * v;
      ERFINV_TAP(s0, 0)
      ERFINV_TAP(s1, 16)
      ERFINV_TAP(s2, 32)
      ERFINV_TAP(s3, 48)
      ERFINV_TAP(s4, 64)
      ERFINV_TAP(s5, 80)
      ERFINV_TAP(s6, 96)
      ERFINV_TAP(s7, 112)
      ERFINV_TAP(s8, 128)
      ERFINV_TAP(s9, 144)
      ERFINV_TAP(s10, 160)
      ERFINV_TAP(s11, 176)
#undef ERFINV_TAP
    }
    float* yp = y + i;
    std::memcpy(yp, &s0, 64);
    std::memcpy(yp + 16, &s1, 64);
    std::memcpy(yp + 32, &s2, 64);
    std::memcpy(yp + 48, &s3, 64);
    std::memcpy(yp + 64, &s4, 64);
    std::memcpy(yp + 80, &s5, 64);
    std::memcpy(yp + 96, &s6, 64);
    std::memcpy(yp + 112, &s7, 64);
    std::memcpy(yp + 128, &s8, 64);
    std::memcpy(yp + 144, &s9, 64);
    std::memcpy(yp + 160, &s10, 64);
    std::memcpy(yp + 176, &s11, 64);
  }
  return i;
}
#endif

// The AVX2 (x86-64-v3: AVX2 + FMA) / baseline part of correlate_valid.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v3", "default")))
#endif
void correlate_valid_generic(const float* x, int n_out, const float* a, int k, float* y) {
  int i = 0;
  // 96 outputs per block: 12 accumulators + the broadcast tap fit the 16 AVX registers, so
  // the broadcast and loop overhead are shared by 12 multiply-adds (each loads from memory).
  // Every output still sums its taps in order m = 0 .. k-1, as the narrower blocks do.
  for (; i + 96 <= n_out; i += 96) {
    vf8 s0 = {}, s1 = {}, s2 = {}, s3 = {}, s4 = {}, s5 = {}, s6 = {}, s7 = {}, s8 = {},
        s9 = {}, s10 = {}, s11 = {};
    const float* xp = x + i;
    for (int m = 0; m < k; ++m) {
      const float am = a[m];
      const float* p = xp + m;
      vf8 v;
#define ERFINV_TAP(S, OFF)            \
  std::memcpy(&v, p + (OFF), 32);     \
  S += am * v;
      ERFINV_TAP(s0, 0)
      ERFINV_TAP(s1, 8)
      ERFINV_TAP(s2, 16)
      ERFINV_TAP(s3, 24)
      ERFINV_TAP(s4, 32)
      ERFINV_TAP(s5, 40)
      ERFINV_TAP(s6, 48)
      ERFINV_TAP(s7, 56)
      ERFINV_TAP(s8, 64)
      ERFINV_TAP(s9, 72)
      ERFINV_TAP(s10, 80)
      ERFINV_TAP(s11, 88)
#undef ERFINV_TAP
    }
    float* yp = y + i;
    std::memcpy(yp, &s0, 32);
    std::memcpy(yp + 8, &s1, 32);
    std::memcpy(yp + 16, &s2, 32);
    std::memcpy(yp + 24, &s3, 32);
    std::memcpy(yp + 32, &s4, 32);
    std::memcpy(yp + 40, &s5, 32);
    std::memcpy(yp + 48, &s6, 32);
    std::memcpy(yp + 56, &s7, 32);
    std::memcpy(yp + 64, &s8, 32);
    std::memcpy(yp + 72, &s9, 32);
    std::memcpy(yp + 80, &s10, 32);
    std::memcpy(yp + 88, &s11, 32);
  }
  // 32 outputs per block: 4 accumulators stay in registers over all k taps, so each tap is
  // 4 unaligned loads and 4 multiply-adds, no stores.
  for (; i + 32 <= n_out; i += 32) {
    vf8 s0 = {}, s1 = {}, s2 = {}, s3 = {};
    const float* xp = x + i;
    for (int m = 0; m < k; ++m) {
      const float am = a[m];
      vf8 v0, v1, v2, v3;
      std::memcpy(&v0, xp + m, 32);
      std::memcpy(&v1, xp + m + 8, 32);
      std::memcpy(&v2, xp + m + 16, 32);
      std::memcpy(&v3, xp + m + 24, 32);
      s0 += am * v0;
      s1 += am * v1;
      s2 += am * v2;
      s3 += am * v3;
    }
    std::memcpy(y + i, &s0, 32);
    std::memcpy(y + i + 8, &s1, 32);
    std::memcpy(y + i + 16, &s2, 32);
    std::memcpy(y + i + 24, &s3, 32);
  }
  for (; i + 8 <= n_out; i += 8) {
    vf8 s0 = {};
    for (int m = 0; m < k; ++m) {
      vf8 v0;
      std::memcpy(&v0, x + i + m, 32);
      s0 += a[m] * v0;
    }
    std::memcpy(y + i, &s0, 32);
  }
  for (; i < n_out; ++i) {
    float s = 0;
    for (int m = 0; m < k; ++m) s += a[m] * x[i + m];
    y[i] = s;
  }
}

void correlate_valid(const float* x, int n_out, const float* a, int k, float* y) {
  int done = 0;
#ifdef ERFINV_HAVE_AVX512_PATH
  // Runtime dispatch (checks the OS saves the AVX-512 state too); the build runs anywhere.
  static const bool avx512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("fma");
  if (avx512) done = correlate_valid_avx512(x, n_out, a, k, y);
#endif
  if (done < n_out) correlate_valid_generic(x + done, n_out - done, a, k, y + done);
}

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v3", "default")))
#endif
void correlate_columns(const float* x, std::size_t x_stride, int rows_out, int cols, const float* a,
                       int k, float* y, std::size_t y_stride) {
  for (int i = 0; i < rows_out; ++i) {
    float* yr = y + i * y_stride;
    int j = 0;
    for (; j + 32 <= cols; j += 32) {
      vf8 s0 = {}, s1 = {}, s2 = {}, s3 = {};
      for (int m = 0; m < k; ++m) {
        const float am = a[m];
        const float* xp = x + (i + m) * x_stride + j;
        vf8 v0, v1, v2, v3;
        std::memcpy(&v0, xp, 32);
        std::memcpy(&v1, xp + 8, 32);
        std::memcpy(&v2, xp + 16, 32);
        std::memcpy(&v3, xp + 24, 32);
        s0 += am * v0;
        s1 += am * v1;
        s2 += am * v2;
        s3 += am * v3;
      }
      std::memcpy(yr + j, &s0, 32);
      std::memcpy(yr + j + 8, &s1, 32);
      std::memcpy(yr + j + 16, &s2, 32);
      std::memcpy(yr + j + 24, &s3, 32);
    }
    for (; j < cols; ++j) {
      float s = 0;
      for (int m = 0; m < k; ++m) s += a[m] * x[(i + m) * x_stride + j];
      yr[j] = s;
    }
  }
}

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v3", "default")))
#endif
void divide_offset(const float* d, const float* b, float c1, float c2, int n, float* out) {
  int i = 0;
  for (; i + 8 <= n; i += 8) {
    vf8 vd, vb;
    std::memcpy(&vd, d + i, 32);
    std::memcpy(&vb, b + i, 32);
    const vf8 q = vd / ((vb + c1) + c2);
    std::memcpy(out + i, &q, 32);
  }
  for (; i < n; ++i) out[i] = d[i] / (b[i] + c1 + c2);
}

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v3", "default")))
#endif
void multiply_clamped(const float* y, const float* b, int n, bool non_negative, float* out) {
  int i = 0;
  const vf8 zero = {};
  for (; i + 8 <= n; i += 8) {
    vf8 vy, vb;
    std::memcpy(&vy, y + i, 32);
    std::memcpy(&vb, b + i, 32);
    vf8 v = vy * vb;
    if (non_negative) v = v < zero ? zero : v;  // std::max(v, 0): NaN passes as before
    std::memcpy(out + i, &v, 32);
  }
  for (; i < n; ++i) {
    const float v = y[i] * b[i];
    out[i] = non_negative ? std::max(v, 0.f) : v;
  }
}

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v3", "default")))
#endif
void update_scaled(const float* y, const float* b, const float* scale, float min_scale, int n,
                   bool non_negative, float* out) {
  int i = 0;
  const vf8 zero = {}, ms = zero + min_scale;
  for (; i + 8 <= n; i += 8) {
    vf8 vy, vb, vs;
    std::memcpy(&vy, y + i, 32);
    std::memcpy(&vb, b + i, 32);
    std::memcpy(&vs, scale + i, 32);
    vf8 v = vs > ms ? vy * vb / vs : vy;
    if (non_negative) v = v < zero ? zero : v;
    std::memcpy(out + i, &v, 32);
  }
  for (; i < n; ++i) {
    const float v = scale[i] > min_scale ? y[i] * b[i] / scale[i] : y[i];
    out[i] = non_negative ? std::max(v, 0.f) : v;
  }
}

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v3", "default")))
#endif
void offset_clamped(const float* g, float c, int n, bool non_negative, float* out) {
  int i = 0;
  const vf8 zero = {};
  for (; i + 8 <= n; i += 8) {
    vf8 v;
    std::memcpy(&v, g + i, 32);
    v = v + c;
    if (non_negative) v = v < zero ? zero : v;
    std::memcpy(out + i, &v, 32);
  }
  for (; i < n; ++i) {
    const float v = g[i] + c;
    out[i] = non_negative ? std::max(v, 0.f) : v;
  }
}

RowFftCorrelator::RowFftCorrelator(int n, const cv::Mat& a)
    : n_(n), k_(a.cols), m_(cv::getOptimalDFTSize(n + a.cols - 1)) {
  cv::Mat padded = cv::Mat::zeros(1, m_, CV_32F);
  a.reshape(1, 1).copyTo(padded(cv::Rect(0, 0, k_, 1)));
  cv::dft(padded, spectrum_);
  buf_ = cv::Mat::zeros(1, m_, CV_32F);
}

void RowFftCorrelator::correlate(const float* x, float* y) {
  float* b = buf_.ptr<float>(0);
  std::memcpy(b, x, sizeof(float) * (n_ + k_ - 1));
  std::memset(b + n_ + k_ - 1, 0, sizeof(float) * (m_ - n_ - k_ + 1));
  cv::dft(buf_, freq_);
  cv::mulSpectrums(freq_, spectrum_, freq_, 0, true);  // conj: correlation
  cv::dft(freq_, out_, cv::DFT_INVERSE | cv::DFT_SCALE | cv::DFT_REAL_OUTPUT);
  std::memcpy(y, out_.ptr<float>(0), sizeof(float) * n_);
}

void RowFftCorrelator::convolve_full(const float* r, float* w) {
  float* b = buf_.ptr<float>(0);
  std::memcpy(b, r, sizeof(float) * n_);
  std::memset(b + n_, 0, sizeof(float) * (m_ - n_));
  cv::dft(buf_, freq_);
  cv::mulSpectrums(freq_, spectrum_, freq_, 0, false);
  cv::dft(freq_, out_, cv::DFT_INVERSE | cv::DFT_SCALE | cv::DFT_REAL_OUTPUT);
  std::memcpy(w, out_.ptr<float>(0), sizeof(float) * (n_ + k_ - 1));
}

}  // namespace erfinv_stage
