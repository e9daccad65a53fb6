#include "erfinv_stage/core/psf_distance.hpp"

#include <algorithm>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

namespace {

void require_centred(const char* name, const cv::Mat& k) {
  if (k.empty()) throw InvalidArgument(std::string(name) + " kernel size", 0, "must be non-empty");
  if (k.cols % 2 == 0 || k.rows % 2 == 0)
    throw InvalidArgument(std::string(name) + " kernel width", k.cols % 2 == 0 ? k.cols : k.rows,
                          "width and height must be odd (a centre pixel)");
}

cv::Mat centred_on(const cv::Mat& k, cv::Size size) {
  cv::Mat out = cv::Mat::zeros(size, CV_64F);
  cv::Mat k64;
  k.convertTo(k64, CV_64F);
  k64.copyTo(out(cv::Rect((size.width - k.cols) / 2, (size.height - k.rows) / 2, k.cols, k.rows)));
  return out;
}

}  // namespace

double psf_l1_distance(const cv::Mat& a, const cv::Mat& b) {
  require_centred("a", a);
  require_centred("b", b);
  const cv::Size size(std::max(a.cols, b.cols), std::max(a.rows, b.rows));
  return cv::norm(centred_on(a, size), centred_on(b, size), cv::NORM_L1);
}

}  // namespace erfinv_stage
