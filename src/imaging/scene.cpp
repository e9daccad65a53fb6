#include "erfinv_stage/imaging/scene.hpp"

#include <opencv2/imgproc.hpp>

#include <random>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/image_io.hpp"

namespace erfinv_stage {

std::string default_scene_path() {
  return "/usr/share/visp-images-data/ViSP-images/Solvay/"
         "Solvay_conference_1927_Version2_2126x1463.png";
}

void validate_scene(const cv::Mat& scene) {
  if (scene.empty()) throw InvalidArgument("scene size", 0, "must not be empty");
  if (scene.type() != CV_32FC1)
    throw InvalidArgument("scene type", scene.type(), "must be CV_32FC1 (" + number(CV_32FC1) + ")");
  if (!cv::checkRange(scene, true, nullptr, 0.0, 1.0 + 1e-6)) {
    double lo = 0, hi = 0;
    cv::minMaxLoc(scene, &lo, &hi);
    throw InvalidArgument("scene pixel value", lo < 0 ? lo : hi, "must be finite and within [0, 1]");
  }
}

cv::Mat load_scene(const std::string& path, double scale) {
  require_positive("scene scale", scale);
  cv::Mat scene = read_image(path, ImageColour::Gray);
  if (std::lround(scene.cols * scale) < 1 || std::lround(scene.rows * scale) < 1)
    throw InvalidArgument("scene scale", scale, "leaves no pixel of the " + std::to_string(scene.cols) +
                          "x" + std::to_string(scene.rows) + " px image " + path);
  if (scale != 1.0) {
    cv::Mat resized;
    cv::resize(scene, resized, cv::Size(), scale, scale, scale < 1 ? cv::INTER_AREA : cv::INTER_CUBIC);
    cv::min(cv::max(resized, 0.0), 1.0, scene);  // cubic overshoot
  }
  validate_scene(scene);
  return scene;
}

std::vector<std::string> generated_scene_names() { return {"texture", "checkerboard", "bars"}; }

cv::Mat generate_scene(const std::string& kind, cv::Size size, std::uint64_t seed) {
  require_at_least("scene width", size.width, 1);
  require_at_least("scene height", size.height, 1);
  cv::Mat scene(size, CV_32FC1, cv::Scalar(0));
  if (kind == "texture") {
    std::mt19937_64 rng(seed);
    std::normal_distribution<float> normal(0.f, 1.f);
    for (int scale : {2, 4, 8, 16, 32}) {  // octaves, each smoothed at its own scale
      cv::Mat octave(size, CV_32FC1);
      for (int r = 0; r < size.height; ++r)
        for (float* p = octave.ptr<float>(r); p != octave.ptr<float>(r) + size.width; ++p) *p = normal(rng);
      cv::GaussianBlur(octave, octave, cv::Size(), scale * 0.5, scale * 0.5, cv::BORDER_REFLECT);
      cv::Scalar mean, sd;
      cv::meanStdDev(octave, mean, sd);
      scene += (octave - mean[0]) / (sd[0] + 1e-12) * (0.1 * std::sqrt(scale / 2.0));
    }
    scene = scene * (0.2 / 1.0) + 0.5;  // ~ +-3 sd inside [0, 1]
    cv::min(cv::max(scene, 0.02), 0.98, scene);
  } else if (kind == "checkerboard") {
    for (int r = 0; r < size.height; ++r)
      for (int c = 0; c < size.width; ++c)
        scene.at<float>(r, c) = ((r / 16 + c / 16) % 2) ? 0.8f : 0.2f;
  } else if (kind == "bars") {
    // Phase of a chirp from 1/64 to 1/4 cycles per pixel across the width.
    const double f0 = 1.0 / 64, f1 = 1.0 / 4, w = size.width;
    for (int c = 0; c < size.width; ++c) {
      const double phase = 2 * M_PI * (f0 * c + (f1 - f0) * c * c / (2 * w));
      const float v = std::sin(phase) >= 0 ? 0.8f : 0.2f;
      scene.col(c).setTo(v);
    }
  } else {
    throw InvalidArgument("generated scene '" + kind + "'", NAN,
                          "must be one of texture, checkerboard, bars");
  }
  return scene;
}

}  // namespace erfinv_stage
