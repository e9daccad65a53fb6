// Frames as the trackers want them: one 8-bit grey channel (ViSP's vpImage<unsigned char>).
#pragma once

#include <opencv2/core.hpp>

#include <string>

namespace erfinv_stage {

// Any of CV_8U/16U/32F/64F with 1, 3 or 4 channels -> CV_8UC1. Float images are taken as
// [0, 1], 16-bit as [0, 65535]. Throws InvalidArgument for an empty image.
cv::Mat to_tracking_gray(const cv::Mat& image);

// A frame of a sequence for a tracker: `gray` = to_tracking_gray(frame). False, with the reason,
// when the frame cannot be converted or its size is not the reference's `size`.
bool tracking_frame(const cv::Mat& frame, cv::Size size, cv::Mat& gray, std::string& reason);

// RMS of the Sobel gradient magnitude over `roi` (grey levels per pixel, 0..255 scale):
// a flat or nearly flat zone cannot be registered.
double texture_strength(const cv::Mat& gray, const cv::Rect& roi);
// Throws std::runtime_error ("textureless scene: ...") when texture_strength(gray, roi) is
// below min_texture.
void require_texture(const cv::Mat& gray, const cv::Rect& roi, double min_texture);

// Zero-normalised cross-correlation of `templ` (CV_8U/32F, size w x h) with the patch of
// `image` whose top-left corner is at (x, y), bilinear at sub-pixel positions.
// Returns -1 when the patch leaves the image.
double zncc_at(const cv::Mat& image, const cv::Mat& templ, double x, double y);

}  // namespace erfinv_stage
