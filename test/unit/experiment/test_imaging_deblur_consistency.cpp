// The image formation (imaging) and the deconvolution (Richardson-Lucy) agree on the PSF's
// orientation: an exposure integrated directly from sub-pixel-shifted views (independent of the
// PSF code) is restored by RL with the PSF of that motion, and not by its mirror image.
#include <gtest/gtest.h>

#include <cmath>

#include "erfinv_stage/imaging/exposure_renderer.hpp"
#include "erfinv_stage/deconvolution/richardson_lucy.hpp"
#include "erfinv_stage/imaging/scene.hpp"

using namespace erfinv_stage;

TEST(ImagingDeblurConsistency, RestoringWithThePsfOfTheMotionBeatsItsMirror) {
  CameraModel cam;
  cam.sensor_width = 160;
  cam.sensor_height = 100;  // 8 px/mm, motion toward -columns (180 deg)
  const ExposureRenderer r(generate_scene("texture", cv::Size(400, 260), 5), cam, 60.0);
  // Accelerating from rest over 57 -> 63 mm: a strongly asymmetric PSF.
  std::vector<double> t, x;
  for (int i = 0; i <= 2000; ++i) {
    t.push_back(0.5 * i / 2000);
    x.push_back(57.0 + 24.0 * t.back() * t.back());
  }
  const SampledMotion m(t, x);
  const cv::Mat blurred = r.render_reference(m, 0.0, 0.5);
  const cv::Mat latent = r.view(60.0);
  const Psf k = r.psf(m, 0.0, 0.5, 60.0);
  cv::Mat mirrored;
  cv::flip(k.kernel, mirrored, -1);
  RlOptions opt;
  opt.iterations = 40;
  opt.boundary = RlBoundary::Symmetric;
  const cv::Mat right = richardson_lucy(blurred, k.kernel, opt).image;
  const cv::Mat wrong = richardson_lucy(blurred, mirrored, opt).image;
  const cv::Rect inner(30, 15, 100, 70);  // away from the borders
  auto rms = [&](const cv::Mat& a) {
    return cv::norm(a(inner), latent(inner), cv::NORM_L2) / std::sqrt(static_cast<double>(inner.area()));
  };
  const double e_blurred = rms(blurred), e_right = rms(right), e_wrong = rms(wrong);
  std::printf("RMS to the latent view: blurred %.4f, RL with K %.4f, RL with mirrored K %.4f\n",
              e_blurred, e_right, e_wrong);
  EXPECT_LT(e_right, 0.7 * e_blurred);
  EXPECT_LT(e_right, 0.5 * e_wrong);
}
