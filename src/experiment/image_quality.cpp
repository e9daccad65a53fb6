#include "erfinv_stage/experiment/image_quality.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <string>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {
namespace {

constexpr int kSsimWindow = 11;
constexpr double kSsimSigma = 1.5;

void require_pair(const cv::Mat& a, const cv::Mat& b) {
  if (a.empty()) throw InvalidArgument("image rows", 0, "the image must not be empty");
  if (a.channels() != 1 || b.channels() != 1)
    throw InvalidArgument("image channels", a.channels() != 1 ? a.channels() : b.channels(),
                          "quality metrics need single-channel images");
  if (a.size() != b.size())
    throw InvalidArgument("image columns", b.cols,
                          "must match the reference image, " + number(a.cols) + "x" +
                              number(a.rows) + " (got " + number(b.cols) + "x" +
                              number(b.rows) + ")");
}

cv::Mat as_double(const cv::Mat& m) {
  cv::Mat d;
  m.convertTo(d, CV_64F);
  return d;
}

}  // namespace

cv::Rect interior_region(cv::Size frame, cv::Size kernel) {
  const int bx = (kernel.width - 1) / 2, by = (kernel.height - 1) / 2;
  const int w = frame.width - 2 * bx, h = frame.height - 2 * by;
  if (w <= 0) throw InvalidArgument("image width", frame.width,
                                    "must exceed the kernel width - 1 = " + number(2 * bx) +
                                        " to leave an interior");
  if (h <= 0) throw InvalidArgument("image height", frame.height,
                                    "must exceed the kernel height - 1 = " + number(2 * by) +
                                        " to leave an interior");
  return cv::Rect(bx, by, w, h);
}

double mean_squared_error(const cv::Mat& a, const cv::Mat& b) {
  require_pair(a, b);
  const double n = static_cast<double>(a.total());
  const double norm = cv::norm(as_double(a), as_double(b), cv::NORM_L2);
  return norm * norm / n;
}

double psnr_from_mse(double mse) {
  require_non_negative("mse", mse);
  if (mse == 0) return std::numeric_limits<double>::infinity();
  return 10.0 * std::log10(1.0 / mse);
}

cv::Mat structural_similarity_map(const cv::Mat& a, const cv::Mat& b) {
  require_pair(a, b);
  if (a.cols < kSsimWindow || a.rows < kSsimWindow)
    throw InvalidArgument("image side", std::min(a.cols, a.rows),
                          "SSIM needs at least " + number(kSsimWindow) + " pixels per side");
  const cv::Mat x = as_double(a), y = as_double(b);
  const double c1 = 0.01 * 0.01, c2 = 0.03 * 0.03;  // (K L)^2 with L = 1
  const cv::Size win(kSsimWindow, kSsimWindow);
  // The border mode does not matter: only the "valid" part of each map is kept.
  auto blur = [&](const cv::Mat& m) {
    cv::Mat out;
    cv::GaussianBlur(m, out, win, kSsimSigma, kSsimSigma, cv::BORDER_REFLECT);
    return out;
  };
  const cv::Mat mx = blur(x), my = blur(y);
  const cv::Mat sxx = blur(x.mul(x)) - mx.mul(mx);
  const cv::Mat syy = blur(y.mul(y)) - my.mul(my);
  const cv::Mat sxy = blur(x.mul(y)) - mx.mul(my);
  const cv::Mat num = (2 * mx.mul(my) + c1).mul(2 * sxy + c2);
  const cv::Mat den = (mx.mul(mx) + my.mul(my) + c1).mul(sxx + syy + c2);
  cv::Mat map;
  cv::divide(num, den, map);
  const int r = kSsimWindow / 2;
  return map(cv::Rect(r, r, a.cols - 2 * r, a.rows - 2 * r)).clone();
}

double structural_similarity(const cv::Mat& a, const cv::Mat& b) {
  return cv::mean(structural_similarity_map(a, b))[0];
}

std::vector<ImageQuality> image_quality(const cv::Mat& restored, const cv::Mat& latent,
                                        const std::vector<cv::Rect>& regions, bool with_ssim) {
  require_pair(latent, restored);
  const cv::Rect frame(0, 0, latent.cols, latent.rows);
  for (const cv::Rect& region : regions) {
    if ((region & frame) != region || region.empty())
      throw InvalidArgument("region x", region.x,
                            "the region must be non-empty and lie inside the " +
                                number(latent.cols) + "x" + number(latent.rows) + " frame");
    if (with_ssim && (region.width < kSsimWindow || region.height < kSsimWindow))
      throw InvalidArgument("region side", std::min(region.width, region.height),
                            "SSIM needs at least " + number(kSsimWindow) + " pixels per side");
  }
  cv::Mat map;
  if (with_ssim && !regions.empty()) map = structural_similarity_map(restored, latent);
  std::vector<ImageQuality> out;
  for (const cv::Rect& region : regions) {
    ImageQuality q;
    q.mse = mean_squared_error(restored(region), latent(region));
    q.psnr = psnr_from_mse(q.mse);
    q.ssim = std::numeric_limits<double>::quiet_NaN();
    if (with_ssim)  // windows inside the region: map positions [x, x + w - 10)
      q.ssim = cv::mean(map(cv::Rect(region.x, region.y, region.width - 2 * (kSsimWindow / 2),
                                     region.height - 2 * (kSsimWindow / 2))))[0];
    out.push_back(q);
  }
  return out;
}

ImageQuality image_quality(const cv::Mat& restored, const cv::Mat& latent, cv::Rect region) {
  require_pair(latent, restored);
  if (region.empty()) region = cv::Rect(0, 0, latent.cols, latent.rows);
  return image_quality(restored, latent, std::vector<cv::Rect>{region}).front();
}

}  // namespace erfinv_stage
