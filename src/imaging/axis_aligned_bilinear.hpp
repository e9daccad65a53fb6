// cv::warpAffine (INTER_LINEAR | WARP_INVERSE_MAP, BORDER_REPLICATE) for a map without rotation
// or shear (m(0, 1) = m(1, 0) = 0), done separably: each output column's and row's taps and
// weights are computed once, in double precision (warpAffine rounds them to 1/32 px). OpenCV's
// float warpAffine took 1.9 ms for a 640x480 view on the 2-core VM (thread CPU, load 7); this
// takes a fraction of that (erfinv_bench_render, the tracking camera's blur+view).
#pragma once

#include <opencv2/core.hpp>

namespace erfinv_stage {

// out(y, x) = src(m(1, 1) y + m(1, 2), m(0, 0) x + m(0, 2)), bilinear, the border replicated.
// src: CV_32FC1; out: CV_32FC1 of `size` (its buffer reused when it fits).
void axis_aligned_bilinear(const cv::Mat& src, const cv::Matx23d& m, cv::Size size, cv::Mat& out);

}  // namespace erfinv_stage
