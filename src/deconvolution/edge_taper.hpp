// Edge tapering before periodic deconvolution (MATLAB's edgetaper): near the image edges the
// observed image is blended with its own circular blur, so the wrap-around seam the periodic
// model assumes is smooth and does not ring.
//   J = alpha I + (1 - alpha) (PSF (*) I, circular),
//   alpha = (1 - beta_rows) (x) (1 - beta_cols), beta = normalised circular autocorrelation of
//   the PSF's projection on that axis. An axis along which the PSF is 1 pixel wide is not
//   tapered (a 1 x N PSF creates no seam between rows; edgetaper would blur the first and
//   last rows).
// J is clipped to the range of I.
#pragma once

#include <opencv2/core.hpp>

namespace erfinv_stage {

// image: CV_32FC1; kernel: CV_32FC1, sums to 1, not larger than the image.
cv::Mat edge_taper(const cv::Mat& image, const cv::Mat& kernel);

}  // namespace erfinv_stage
