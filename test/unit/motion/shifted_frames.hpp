// Test scenes and frames of them with known content shifts (exact bilinear).
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <string>

namespace erfinv_stage {
namespace test {

inline std::string visp_image(const std::string& name) {
  return "/usr/share/visp-images-data/ViSP-images/" + name;
}

// A grey scene (CV_32F in [0,1]): a ViSP image, or "noise" (smoothed random texture).
inline cv::Mat load_scene(const std::string& name) {
  cv::Mat out;
  if (name == "noise") {
    cv::Mat n(600, 800, CV_32F);
    cv::RNG rng(7);
    rng.fill(n, cv::RNG::UNIFORM, 0.0, 1.0);
    cv::GaussianBlur(n, out, cv::Size(0, 0), 2.0);
    cv::normalize(out, out, 0.05, 0.95, cv::NORM_MINMAX);
    return out;
  }
  const cv::Mat im = cv::imread(visp_image(name), cv::IMREAD_GRAYSCALE);
  if (im.empty()) return out;
  im.convertTo(out, CV_32F, 1.0 / 255.0);
  return out;
}

// The frame (size w x h) a camera sees when the content is displaced by (dx, dy) px from the
// view whose top-left corner is at (ox, oy) in the scene: frame(u, v) = scene(u + ox - dx,
// v + oy - dy), so a scene point at (u, v) of the reference frame is at (u + dx, v + dy).
// Bilinear with exact weights (cv::warpAffine rounds them to 1/32 px). The view must stay
// inside the scene.
inline cv::Mat shifted_frame(const cv::Mat& scene, int w, int h, double ox, double oy, double dx,
                             double dy) {
  const double X = ox - dx, Y = oy - dy;
  const int ix = static_cast<int>(std::floor(X)), iy = static_cast<int>(std::floor(Y));
  const double fx = X - ix, fy = Y - iy;
  if (ix < 0 || iy < 0 || ix + w + 1 > scene.cols || iy + h + 1 > scene.rows) return cv::Mat();
  auto at = [&](int a, int b) { return scene(cv::Rect(ix + a, iy + b, w, h)); };
  cv::Mat out = (1 - fx) * (1 - fy) * at(0, 0) + fx * (1 - fy) * at(1, 0) +
                (1 - fx) * fy * at(0, 1) + fx * fy * at(1, 1);
  return out;
}

// Adds Gaussian read noise of standard deviation sigma (images on [0, 1]), seeded.
inline cv::Mat with_noise(const cv::Mat& image, double sigma, int seed) {
  cv::Mat n(image.size(), CV_32F);
  cv::RNG rng(seed);
  rng.fill(n, cv::RNG::NORMAL, 0.0, sigma);
  return image + n;
}

}  // namespace test
}  // namespace erfinv_stage
