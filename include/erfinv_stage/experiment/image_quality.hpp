// Quality of a restored image against the latent (sharp) image: MSE, PSNR and SSIM, over a
// region of the frame. Images are single-channel float in [0,1] (data range 1).
//
// SSIM is Wang et al. (2004) exactly as their reference code: an 11x11 Gaussian window with
// sigma 1.5, K1 = 0.01, K2 = 0.03, L = 1, population (biased) covariances, and the mean of the
// SSIM map over the positions where the whole window lies inside the region ("valid"). This
// equals scikit-image's structural_similarity(gaussian_weights=True, sigma=1.5,
// use_sample_covariance=False, data_range=1).
#pragma once

#include <opencv2/core.hpp>

#include <vector>

namespace erfinv_stage {

struct ImageQuality {
  double mse = 0;   // mean squared error
  double psnr = 0;  // 10 log10(1 / mse), dB; +inf when mse == 0
  double ssim = 0;  // in [-1, 1], 1 for identical images
};

// The interior of a frame of `frame` size that a kernel of `kernel` size (odd sides) can
// reach without the border: (kernel.width-1)/2 columns and (kernel.height-1)/2 rows are
// dropped on each side. Throws InvalidArgument when nothing is left.
cv::Rect interior_region(cv::Size frame, cv::Size kernel);

double mean_squared_error(const cv::Mat& a, const cv::Mat& b);
double psnr_from_mse(double mse);
// Throws InvalidArgument when a side of the images is below the 11-pixel window.
double structural_similarity(const cv::Mat& a, const cv::Mat& b);

// The SSIM map at the "valid" positions of the whole frame: entry (r, c) is the window
// centred on pixel (r + 5, c + 5). A region's SSIM is the mean of this map over the positions
// whose window lies inside the region, so one map serves every region.
cv::Mat structural_similarity_map(const cv::Mat& a, const cv::Mat& b);

// All three over `region` of both images (the whole frame when region is empty).
// Throws InvalidArgument on empty, multi-channel or mismatched images, or a region outside.
ImageQuality image_quality(const cv::Mat& restored, const cv::Mat& latent,
                           cv::Rect region = cv::Rect());
// The same for several regions, sharing one SSIM map; `with_ssim` false leaves ssim at NaN.
std::vector<ImageQuality> image_quality(const cv::Mat& restored, const cv::Mat& latent,
                                        const std::vector<cv::Rect>& regions,
                                        bool with_ssim = true);

}  // namespace erfinv_stage
