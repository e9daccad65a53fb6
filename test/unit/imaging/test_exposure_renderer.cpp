// Image formation: the convolution path (B = K (x) L, K the PSF of the motion) against direct
// integration of sub-pixel-shifted views, the orientation convention, and bad inputs.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <string>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/exposure_profile.hpp"
#include "erfinv_stage/core/profile_factory.hpp"
#include "erfinv_stage/imaging/exposure_renderer.hpp"
#include "erfinv_stage/imaging/scene.hpp"

using namespace erfinv_stage;

namespace {

constexpr double kXeps = 60.0;  // mm
constexpr double kTc = 1.0;     // s

CameraModel small_camera(double angle_deg = 180.0) {
  CameraModel cam;
  cam.sensor_width = 160;
  cam.sensor_height = 100;
  cam.focal_length_px = 2400;
  cam.working_distance_mm = 300;  // 8 px/mm
  cam.motion_angle_deg = angle_deg;
  return cam;
}

// The profile's window motion at t = t_c + s, with 0.1 s of constant entry/exit speed around it.
SampledMotion profile_motion(const std::string& name, double entry_speed = 50.0) {
  ProfileSpec spec;
  spec.name = name;
  spec.tau = 0.5;
  spec.gamma = 3.0;
  spec.entry_speed = name == "erfinv" ? entry_speed : 0.0;
  auto p = make_profile(spec);
  std::vector<double> t, x;
  const int n = 4001;
  const double v = p->entry_speed(), pad = 0.1;
  t.push_back(kTc - spec.tau / 2 - pad);
  x.push_back(kXeps - spec.gamma - v * pad);
  for (int i = 0; i < n; ++i) {
    const double s = -spec.tau / 2 + spec.tau * i / (n - 1);
    t.push_back(kTc + s);
    x.push_back(kXeps + p->position(s));
  }
  t.push_back(kTc + spec.tau / 2 + pad);
  x.push_back(kXeps + spec.gamma + v * pad);
  return SampledMotion(t, x);
}

double rms(const cv::Mat& a, const cv::Mat& b) {
  return cv::norm(a, b, cv::NORM_L2) / std::sqrt(static_cast<double>(a.total()));
}

cv::Mat texture() { return generate_scene("texture", cv::Size(400, 260), 5); }

}  // namespace

TEST(ExposureRenderer, ConvolutionPathMatchesDirectIntegration) {
  const cv::Mat solvay = load_scene(default_scene_path(), 0.2);  // 425 x 293
  for (const cv::Mat& scene : {texture(), solvay}) {
    ExposureRenderer r(scene, small_camera(), kXeps);
    for (const std::string name : {"erfinv", "linear", "parabolic"}) {
      const SampledMotion m = profile_motion(name);
      const cv::Mat fast = r.render_fast(m, kTc - 0.25, kTc + 0.25, kXeps);
      const cv::Mat ref = r.render_reference(m, kTc - 0.25, kTc + 0.25);
      const double e = rms(fast, ref);
      EXPECT_LE(e, 1e-3) << name << " scene " << scene.size();
      // Blur is real: the exposure differs from the sharp view by far more than that.
      EXPECT_GT(rms(fast, r.view(kXeps)), 20 * e) << name;
      RecordProperty("rms_" + name + "_" + std::to_string(scene.cols), std::to_string(e));
      std::printf("fast vs reference, %s, %dx%d scene: RMS %.2e\n", name.c_str(), scene.cols,
                  scene.rows, e);
    }
  }
}

TEST(ExposureRenderer, VerticalMotionUsesA2DKernel) {
  ExposureRenderer r(texture(), small_camera(90.0), kXeps);
  const SampledMotion m = profile_motion("erfinv");
  Psf k;
  const cv::Mat fast = r.render_fast(m, kTc - 0.25, kTc + 0.25, kXeps, &k);
  EXPECT_GT(k.kernel.rows, 40);  // along the rows
  EXPECT_LE(rms(fast, r.render_reference(m, kTc - 0.25, kTc + 0.25)), 1e-3);
}

TEST(ExposureRenderer, CameraMovingPlusXSeesTheSceneMoveToMinusColumns) {
  ExposureRenderer r(texture(), small_camera(), kXeps);
  const cv::Mat a = r.view(kXeps), b = r.view(kXeps + 1.0);  // +1 mm = +8 px of carriage
  // b(row, col) == a(row, col + 8): what was at column c + 8 is now at column c.
  EXPECT_LT(cv::norm(b.colRange(0, 152), a.colRange(8, 160), cv::NORM_INF), 1e-6);
  EXPECT_GT(cv::norm(b, a, cv::NORM_INF), 0.1);
  ExposureRenderer flipped(texture(), small_camera(0.0), kXeps);
  const cv::Mat c = flipped.view(kXeps), d = flipped.view(kXeps + 1.0);
  EXPECT_LT(cv::norm(d.colRange(8, 160), c.colRange(0, 152), cv::NORM_INF), 1e-6);
}

TEST(ExposureRenderer, PsfOrientationIsTheOneTheImageIsFormedWith) {
  // An asymmetric motion (accelerating from rest): K and its mirror image differ, so only the
  // right orientation reproduces the integrated exposure.
  std::vector<double> t, x;
  for (int i = 0; i <= 2000; ++i) {
    t.push_back(0.5 * i / 2000);
    x.push_back(57.0 + 24.0 * t.back() * t.back());  // 57 -> 63 mm
  }
  const SampledMotion m(t, x);
  ExposureRenderer r(texture(), small_camera(), kXeps);
  Psf k;
  const cv::Mat fast = r.render_fast(m, 0.0, 0.5, kXeps, &k);
  const cv::Mat ref = r.render_reference(m, 0.0, 0.5);
  EXPECT_LE(rms(fast, ref), 1e-3);
  // Correlating with K instead of convolving (the mirrored PSF) is far off.
  cv::Mat wrong;
  cv::filter2D(r.view(kXeps), wrong, CV_32F, k.kernel, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  const cv::Rect inner(30, 10, 100, 80);
  EXPECT_GT(rms(wrong(inner), ref(inner)), 10 * rms(fast(inner), ref(inner)));
}

TEST(ExposureRenderer, BlurredImageIsShiftedByThePsfCentroid) {
  // A symmetric motion centred 1 mm beyond x_ref: the exposure is the view at x_ref displaced by
  // the PSF's offset, +1 mm along the image-motion direction (-columns): -8 px. Template matching
  // (OpenCV) measures it independently of the PSF code.
  ExposureRenderer r(texture(), small_camera(), kXeps);
  const SampledMotion m = profile_motion("erfinv");
  Psf k;
  const cv::Mat b = r.render_fast(m, kTc - 0.25, kTc + 0.25, kXeps - 1.0, &k);
  const cv::Mat l = r.view(kXeps - 1.0);
  const cv::Rect patch(40, 20, 80, 60);
  cv::Mat score;
  cv::matchTemplate(l, b(patch), score, cv::TM_CCOEFF_NORMED);
  cv::Point best;
  cv::minMaxLoc(score, nullptr, nullptr, nullptr, &best);
  // b(p) = l(p + 8 columns): the patch of b is found 8 columns to the right in l.
  EXPECT_NEAR(best.x - patch.x, 8, 1);  // integer peak of a blurred match; the sign is the point
  EXPECT_NEAR(best.y - patch.y, 0, 1);
  // And the kernel's mass sits on the -column side of its centre by the same 8 px.
  double centroid = 0;
  for (int c = 0; c < k.kernel.cols; ++c)
    centroid += (c - (k.kernel.cols - 1) / 2.0) * cv::sum(k.kernel.col(c))[0];
  EXPECT_NEAR(centroid, -8.0, 0.05);
}

TEST(ExposureRenderer, ShortExposureFrames) {
  ExposureRenderer r(texture(), small_camera(), kXeps);
  const SampledMotion m = profile_motion("erfinv");
  // Zero exposure is the sharp view at the carriage position at that time.
  const double t = kTc - 0.2;
  EXPECT_LT(cv::norm(r.render_short(m, t, 0.0), r.view(m.position(t)), cv::NORM_INF), 1e-6);
  // Before the samples the carriage rests at its first position.
  EXPECT_LT(cv::norm(r.render_short(m, 0.0, 1e-3), r.view(m.x().front()), cv::NORM_INF), 1e-5);
  // 1 ms at the entry speed (50 mm/s, 0.4 px): a slight blur that matches integration.
  const cv::Mat frame = r.render_short(m, kTc - 0.3, 1e-3);
  EXPECT_LE(rms(frame, r.render_reference(m, kTc - 0.3005, kTc - 0.2995)), 1e-3);
}

TEST(ExposureRenderer, MotionOffTheSceneIsAnErrorSayingByHowMuch) {
  ExposureRenderer r(texture(), small_camera(), kXeps);
  // 400 px scene, 160 px ROI: +-120 px = +-15 mm around x_c = 60.
  const auto [lo, hi] = r.feasible_range();
  EXPECT_NEAR(lo, 45.0, 1e-9);
  EXPECT_NEAR(hi, 75.0, 1e-9);
  EXPECT_NO_THROW(r.check_in_scene(45.0, 75.0));
  try {
    r.check_in_scene(50.0, 77.5);
    FAIL() << "no throw";
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("by 20 px (2.5 mm)"), std::string::npos) << what;
    EXPECT_NE(what.find("[45, 75]"), std::string::npos) << what;
    EXPECT_DOUBLE_EQ(e.value(), 77.5);
    EXPECT_DOUBLE_EQ(e.nearest_feasible(), 75.0);
  }
  const SampledMotion m = profile_motion("erfinv");
  ExposureRenderer off(texture(), small_camera(), kXeps + 13.0);  // window 57..63 vs 58..88
  EXPECT_THROW(off.render_fast(m, kTc - 0.25, kTc + 0.25, kXeps), InvalidArgument);
  EXPECT_THROW(off.render_reference(m, kTc - 0.25, kTc + 0.25), InvalidArgument);
  EXPECT_THROW(off.view(40.0), InvalidArgument);
  // A scene smaller than the ROI has no feasible position at all.
  EXPECT_THROW(ExposureRenderer(generate_scene("texture", cv::Size(100, 100)), small_camera(), 0).view(0),
               InvalidArgument);
}

TEST(ExposureRenderer, RejectsBadInputs) {
  EXPECT_THROW(ExposureRenderer(cv::Mat(), small_camera(), kXeps), InvalidArgument);
  EXPECT_THROW(ExposureRenderer(cv::Mat(300, 400, CV_32FC1, cv::Scalar(2.0)), small_camera(), kXeps),
               InvalidArgument);
  CameraModel bad = small_camera();
  bad.bit_depth = 7;
  EXPECT_THROW(ExposureRenderer(texture(), bad, kXeps), InvalidArgument);
  EXPECT_THROW(ExposureRenderer(texture(), small_camera(), NAN), InvalidArgument);
  ExposureRenderer r(texture(), small_camera(), kXeps);
  const SampledMotion m = profile_motion("erfinv");
  EXPECT_THROW(r.render_fast(m, kTc, kTc, kXeps), InvalidArgument);
  EXPECT_THROW(r.render_reference(m, kTc + 0.1, kTc, 0.02), InvalidArgument);
  EXPECT_THROW(r.render_reference(m, kTc - 0.1, kTc, 0.0), InvalidArgument);
  EXPECT_THROW(r.render_short(m, kTc, -1e-3), InvalidArgument);
  EXPECT_THROW(SampledMotion({0.0, 0.0}, {1.0, 2.0}), InvalidArgument);  // times not ascending
  EXPECT_THROW(SampledMotion({0.0, 1.0}, {1.0}), InvalidArgument);
  EXPECT_THROW(SampledMotion({0.0, 1.0}, {1.0, NAN}), InvalidArgument);
}

// The stream's path: short frames rendered one after another into one reused buffer, through the
// per-thread scratch images (after a render of another size in the same thread), equal the
// allocating render bit for bit and direct integration (render_reference over the frame's
// 1 ms) within 1e-3 RMS, the bound of ShortExposureFrames; the figures are printed.
TEST(ExposureRenderer, ShortFramesIntoAReusedBufferMatchFreshOnesAndIntegration) {
  const cv::Mat scene = texture();
  CameraModel other = small_camera();
  other.sensor_width = 120;  // another size first: the scratch images must be resized, not reused stale
  ExposureRenderer(scene, other, kXeps).render_short(profile_motion("erfinv"), kTc, 1e-3);
  ExposureRenderer r(scene, small_camera(), kXeps);
  const SampledMotion m = profile_motion("erfinv", 200.0);  // 200 mm/s entry: 1.6 px in 1 ms
  cv::Mat buffer(7, 9, CV_32FC1, cv::Scalar(5));
  double worst = 0;
  for (int k = 0; k < 12; ++k) {
    const double t = kTc - 0.3 + k * 0.05;  // entry, window and exit speeds
    r.render_short(m, t, 1e-3, buffer);
    EXPECT_EQ(cv::norm(buffer, r.render_short(m, t, 1e-3), cv::NORM_INF), 0.0) << "frame " << k;
    worst = std::max(worst, rms(buffer, r.render_reference(m, t - 0.5e-3, t + 0.5e-3)));
  }
  std::printf("short frames into a reused buffer vs direct integration: worst RMS %.2e\n", worst);
  EXPECT_LE(worst, 1e-3);
}
