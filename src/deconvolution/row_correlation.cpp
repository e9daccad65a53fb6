#include "erfinv_stage/row_correlation.hpp"

#include <cstring>

namespace erfinv_stage {

namespace {
// 8 floats; GCC lowers this to AVX registers in the AVX2 clone and to SSE pairs otherwise.
typedef float vf8 __attribute__((vector_size(32)));
}  // namespace

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v3", "default")))
#endif
void correlate_valid(const float* x, int n_out, const float* a, int k, float* y) {
  int i = 0;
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
