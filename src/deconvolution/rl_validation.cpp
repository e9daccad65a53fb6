#include "rl_validation.hpp"

#include <cmath>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/psf.hpp"

namespace erfinv_stage {
namespace {

std::string at(const char* what, int r, int c) {
  return std::string(what) + "[" + std::to_string(r) + "," + std::to_string(c) + "]";
}

}  // namespace

cv::Mat prepare_psf(const cv::Mat& psf, cv::Size image, std::vector<std::string>& warnings) {
  const double sum = psf_tap_sum(psf);
  require_positive("psf sum", sum);
  if (psf.cols > image.width)
    throw InvalidArgument("psf width", psf.cols,
                          "must be <= the image width " + std::to_string(image.width));
  if (psf.rows > image.height)
    throw InvalidArgument("psf height", psf.rows,
                          "must be <= the image height " + std::to_string(image.height));
  if (std::abs(sum - 1.0) > 1e-6) {
    warnings.push_back("PSF sum " + number(sum) + " is not 1: normalised");
  }
  cv::Mat k, out;
  psf.convertTo(k, CV_64F);  // scaled in double, as the sum was taken
  k.convertTo(out, CV_32F, 1.0 / sum);
  return out;
}

void validate_weights(const cv::Mat& weights, cv::Size image) {
  if (weights.empty()) return;
  if (weights.channels() != 1)
    throw InvalidArgument("weights channels", weights.channels(), "must be 1");
  if (weights.depth() != CV_32F && weights.depth() != CV_64F)
    throw InvalidArgument("weights depth", weights.depth(), "must be CV_32F or CV_64F");
  if (weights.size() != image)
    throw InvalidArgument("weights size", weights.cols * 1.0 * weights.rows,
                          "must match the image, " + std::to_string(image.width) + "x" +
                              std::to_string(image.height) + " (got " +
                              std::to_string(weights.cols) + "x" + std::to_string(weights.rows) +
                              ")");
  cv::Mat w;
  weights.convertTo(w, CV_64F);
  bool any = false;
  for (int r = 0; r < w.rows; ++r)
    for (int c = 0; c < w.cols; ++c) {
      const double v = w.at<double>(r, c);
      require_non_negative(at("weights", r, c), v);
      any = any || v > 0;
    }
  if (!any) throw InvalidArgument("max weight", 0, "at least one weight must be > 0");
}

void validate_observed(const cv::Mat& image, const cv::Mat& weights) {
  if (image.empty()) throw InvalidArgument("image size", 0, "the image must not be empty");
  if (image.depth() != CV_32F && image.depth() != CV_64F)
    throw InvalidArgument("image depth", image.depth(),
                          "must be CV_32F (5) or CV_64F (6); convert 8/16-bit images to float");
  // The weights first: the pixel check below reads them at every pixel of the image.
  validate_weights(weights, image.size());
  if (weights.empty()) {  // fast path: OpenCV's vectorised range check
    cv::Point bad;
    if (cv::checkRange(image, true, &bad)) return;
    const int ch = image.channels();
    cv::Mat row;
    image.row(bad.y).convertTo(row, CV_64F);
    const double* p = row.ptr<double>(0);
    for (int k = 0; k < ch; ++k)
      for (int c = 0; c < image.cols; ++c)
        if (!std::isfinite(p[c * ch + k]))
          throw InvalidArgument(at("image", bad.y, c), p[c * ch + k],
                                "must be finite (give it weight 0 to ignore it)");
  }
  cv::Mat img;
  image.convertTo(img, CV_64F);
  cv::Mat w;
  if (!weights.empty()) weights.convertTo(w, CV_64F);
  const int ch = img.channels();
  for (int r = 0; r < img.rows; ++r) {
    const double* p = img.ptr<double>(r);
    for (int c = 0; c < img.cols; ++c) {
      if (!w.empty() && w.at<double>(r, c) == 0) continue;  // a masked pixel may be NaN
      for (int k = 0; k < ch; ++k)
        if (!std::isfinite(p[c * ch + k]))
          throw InvalidArgument(at("image", r, c), p[c * ch + k],
                                "must be finite (give it weight 0 to ignore it)");
    }
  }
}

}  // namespace erfinv_stage
