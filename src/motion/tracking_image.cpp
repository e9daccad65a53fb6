#include "tracking_image.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/image_io.hpp"

namespace erfinv_stage {

cv::Mat to_tracking_gray(const cv::Mat& image) {
  if (image.empty()) throw InvalidArgument("image.pixels", 0.0, "an image to track must not be empty");
  cv::Mat gray;
  switch (image.channels()) {
    case 1: gray = image; break;
    case 3: cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY); break;
    case 4: cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY); break;
    default:
      throw InvalidArgument("image.channels", image.channels(), "must be 1, 3 or 4");
  }
  if (gray.depth() == CV_8U) return gray.isContinuous() ? gray : gray.clone();
  const double dn = full_scale(gray.depth());
  if (dn == 0) throw InvalidArgument("image.depth", gray.depth(), "must be 8-bit, 16-bit or float");
  cv::Mat out;
  gray.convertTo(out, CV_8U, full_scale(CV_8U) / dn);  // saturating, rounded
  return out;
}

bool tracking_frame(const cv::Mat& frame, cv::Size size, cv::Mat& gray, std::string& reason) {
  try {
    gray = to_tracking_gray(frame);
  } catch (const std::exception& e) {
    reason = e.what();
    return false;
  }
  if (gray.size() != size) {
    std::ostringstream os;
    os << "frame size " << gray.cols << "x" << gray.rows << " differs from the reference's "
       << size.width << "x" << size.height;
    reason = os.str();
    return false;
  }
  return true;
}

void require_texture(const cv::Mat& gray, const cv::Rect& roi, double min_texture) {
  const double texture = texture_strength(gray, roi);
  if (texture < min_texture) {
    std::ostringstream os;
    os << "textureless scene: RMS gradient " << texture << " < min_texture " << min_texture
       << " (grey levels per px)";
    throw std::runtime_error(os.str());
  }
}

double texture_strength(const cv::Mat& gray, const cv::Rect& roi) {
  const cv::Rect r = roi & cv::Rect(0, 0, gray.cols, gray.rows);
  if (r.width < 3 || r.height < 3) return 0.0;
  cv::Mat gx, gy;
  cv::Sobel(gray(r), gx, CV_32F, 1, 0, 3, 1.0 / 8.0);  // 1/8: Sobel's gain, so grey levels / px
  cv::Sobel(gray(r), gy, CV_32F, 0, 1, 3, 1.0 / 8.0);
  const cv::Rect inner(1, 1, r.width - 2, r.height - 2);  // Sobel's border rows are not data
  cv::Mat m = gx(inner).mul(gx(inner)) + gy(inner).mul(gy(inner));
  return std::sqrt(cv::mean(m)[0]);
}

double zncc_at(const cv::Mat& image, const cv::Mat& templ, double x, double y) {
  if (x < 0 || y < 0 || x + templ.cols > image.cols - 1 || y + templ.rows > image.rows - 1) return -1.0;
  // Only the patch's neighbourhood is converted (this runs once per frame).
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const cv::Rect around(x0, y0, templ.cols + 2, templ.rows + 2);
  cv::Mat local, patch, t;
  image(around & cv::Rect(0, 0, image.cols, image.rows)).convertTo(local, CV_32F);
  // getRectSubPix takes the patch centre.
  const cv::Point2f centre(static_cast<float>(x - x0 + (templ.cols - 1) * 0.5),
                           static_cast<float>(y - y0 + (templ.rows - 1) * 0.5));
  cv::getRectSubPix(local, templ.size(), centre, patch, CV_32F);
  templ.convertTo(t, CV_32F);
  cv::Scalar mp, sp, mt, st;
  cv::meanStdDev(patch, mp, sp);
  cv::meanStdDev(t, mt, st);
  if (sp[0] <= 0 || st[0] <= 0) return 0.0;
  const double cov = cv::mean((patch - mp[0]).mul(t - mt[0]))[0];
  return cov / (sp[0] * st[0]);
}

}  // namespace erfinv_stage
