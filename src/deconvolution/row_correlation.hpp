// 1-D valid correlation y[i] = sum_m a[m] x[i + m], i < n_out, the inner loop of the row
// engine: direct (register-blocked, vectorised, AVX2/FMA when the CPU has it) for short
// kernels, and by FFT (OpenCV's DFT, precomputed kernel spectrum) for long ones.
#pragma once

#include <opencv2/core.hpp>

#include <cstddef>

namespace erfinv_stage {

// x has n_out + k - 1 values.
void correlate_valid(const float* x, int n_out, const float* a, int k, float* y);

// Along columns: y(i, j) = sum_m a[m] x(i + m, j) for i < rows_out, j < cols (strides in
// floats); vectorised across each row. x has rows_out + k - 1 rows.
void correlate_columns(const float* x, std::size_t x_stride, int rows_out, int cols, const float* a,
                       int k, float* y, std::size_t y_stride);

// The pointwise RL steps of the common case, vectorised like the correlation:
// out[i] = d[i] / ((b[i] + c1) + c2) (the plain ratio, rl_ratio without damping), and
// out[i] = y[i] * b[i], clamped at 0 when non_negative (rl_update without scale).
// Same operations in the same order as the scalar versions in rl_step.hpp: same results.
void divide_offset(const float* d, const float* b, float c1, float c2, int n, float* out);
void multiply_clamped(const float* y, const float* b, int n, bool non_negative, float* out);
// out[i] = scale[i] > min_scale ? y[i] * b[i] / scale[i] : y[i], clamped at 0 when
// non_negative (rl_update with a scale).
void update_scaled(const float* y, const float* b, const float* scale, float min_scale, int n,
                   bool non_negative, float* out);
// out[i] = g[i] + c, clamped at 0 when non_negative (rl_weighted_data without weights).
void offset_clamped(const float* g, float c, int n, bool non_negative, float* out);

// Fixed row length n and kernel a (k taps); one instance per thread (it owns scratch buffers).
class RowFftCorrelator {
 public:
  RowFftCorrelator(int n, const cv::Mat& a /* 1 x k CV_32F */);
  // y[0 .. n) = valid correlation of x[0 .. n + k - 1) with a.
  void correlate(const float* x, float* y);
  // w[0 .. n + k - 1) = full convolution of r[0 .. n) with a.
  void convolve_full(const float* r, float* w);
  int dft_size() const { return m_; }

 private:
  int n_, k_, m_;
  cv::Mat spectrum_;  // DFT of a, zero-padded to m_, CCS-packed
  cv::Mat buf_, freq_, out_;
};

}  // namespace erfinv_stage
