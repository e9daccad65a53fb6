// How far apart two PSFs are: sum |a - b| over the kernels laid on a common grid, their centre
// pixels aligned (each kernel's centre pixel is x_eps, psf.hpp). 0 = identical, 2 = disjoint.
#pragma once

#include <opencv2/core.hpp>

namespace erfinv_stage {

// Throws InvalidArgument for an empty kernel or an even width/height (no centre pixel).
double psf_l1_distance(const cv::Mat& a, const cv::Mat& b);

}  // namespace erfinv_stage
