#include <algorithm>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/motion/motion_estimate.hpp"
#include "erfinv_stage/motion/motion_sequence.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "erfinv_stage/core/psf_distance.hpp"

#include "motion_faults.hpp"
#include "shifted_frames.hpp"

namespace erfinv_stage {
namespace {

constexpr double kPxPerMm = 8.0;
constexpr double kAngle = 180.0;  // camera columns along +x: content moves to -columns

// Tracks rendered frames of a stage executing the lab plan with `m`'s faults and compares the
// refined PSF with the true (executed) one and the expected (planned) one.
void check_refinement(const test::FaultyMotion& m, TrackingMethod method, const char* what) {
  const CapturePlan plan = test::lab_plan();
  const cv::Mat scene = test::load_scene("Solvay/Solvay_conference_1927_Version2_2126x1463.png");
  ASSERT_FALSE(scene.empty());
  TrackerOptions topt;
  topt.method = method;
  MotionSequence seq(topt);
  const double t0 = plan.exposure_start - 0.25, t1 = plan.exposure_end + 0.25;
  const double x_ref = m.x(t0);
  int seed = 10;
  for (double t : test::times(t0, t1, 1.0 / 200.0)) {
    // Content displacement of a +x move at 180 deg: toward -columns.
    const double dx = -kPxPerMm * (m.x(t) - x_ref);
    const cv::Mat frame = test::shifted_frame(scene, 320, 240, 300, 600, dx, 0.0);
    ASSERT_FALSE(frame.empty()) << "view left the scene at t = " << t;
    seq.add_frame(t, test::with_noise(frame, 0.01, ++seed));
  }
  const ExposureWindow window{plan.exposure_start, plan.exposure_end, plan.request.x_eps};
  const MotionEstimate est = seq.estimate(plan.move, window, ImageToStage{kPxPerMm, kAngle});
  ASSERT_TRUE(est.ok()) << to_string(est.status) << ": " << est.reason;
  EXPECT_EQ(est.psf.source, PsfSource::Measured);
  EXPECT_NO_THROW(validate_psf(est.psf.kernel));
  // The fault is real and seen: the F-test rejects the executed (commanded) motion.
  EXPECT_TRUE(est.fit.comparison.supports_fit) << est.fit.comparison.summary();

  const std::vector<double> tt = test::times(plan.exposure_start - 0.01, plan.exposure_end + 0.01, 1e-4);
  const Psf truth = psf_from_samples(tt, m.xs(tt), window.start, window.end, window.x_eps,
                                     kPxPerMm, kAngle, PsfSource::Executed);
  const Psf expected = psf_from_profile(*plan.profile, kPxPerMm, kAngle);
  const double d_refined = psf_l1_distance(est.psf.kernel, truth.kernel);
  const double d_expected = psf_l1_distance(expected.kernel, truth.kernel);
  std::printf("%s (%s): latency %.4f s, scale %.5f, %zu jumps, rms %.4f mm, %d frames, %d re-inits;"
              " L1 refined %.4f vs expected %.4f (x%.1f)\n",
              what, to_string(method).c_str(), est.fit.latency, est.fit.scale,
              est.fit.jumps.size(), est.fit.residual_rms, est.frames_tracked,
              est.reinitialisations, d_refined, d_expected, d_expected / d_refined);
  EXPECT_LE(3.0 * d_refined, d_expected);
  EXPECT_NEAR(est.fit.latency, m.lag, 0.001);
  EXPECT_NEAR(est.fit.scale / m.scale, 1.0, 0.005);
}

TEST(MotionEstimate, RefinedPsfBeatsExpectedUnderLagScaleAndMissedSteps) {
  const CapturePlan plan = test::lab_plan();
  test::FaultyMotion m(plan.move);
  m.lag = 0.020;
  m.scale = 1.0 / 1.02;
  m.jump_t = plan.exposure_start + 0.12;
  m.jump = -10.0 / 160.0;
  check_refinement(m, TrackingMethod::Template, "lag 20 ms + scale 2% + 10 missed steps");
}

TEST(MotionEstimate, EachFaultAloneKlt) {
  const CapturePlan plan = test::lab_plan();
  test::FaultyMotion lag(plan.move);
  lag.lag = 0.020;
  check_refinement(lag, TrackingMethod::Klt, "lag 20 ms");
  test::FaultyMotion scale(plan.move);
  scale.scale = 1.0 / 1.02;
  check_refinement(scale, TrackingMethod::Klt, "scale 2%");
}

// ---- failure modes: a clear status, and the fallback PSF ----

std::vector<TrackedFrame> synthetic(const test::FaultyMotion& m, double t0, double t1, double fps) {
  std::vector<TrackedFrame> f;
  const double ref = m.x(t0);
  for (double t = t0; t <= t1; t += 1.0 / fps) {
    TrackedFrame tf;
    tf.t = t;
    tf.translation.ok = true;
    tf.translation.dx = -kPxPerMm * (m.x(t) - ref);
    f.push_back(tf);
  }
  return f;
}

class FailureModes : public ::testing::Test {
 protected:
  CapturePlan plan = test::lab_plan();
  ExposureWindow window{plan.exposure_start, plan.exposure_end, plan.request.x_eps};
  ImageToStage geometry{kPxPerMm, kAngle};
  Psf expected = psf_from_profile(*plan.profile, kPxPerMm, kAngle);

  void expect_fallback(const MotionEstimate& e, MotionStatus status, const std::string& word) {
    EXPECT_EQ(e.status, status) << to_string(e.status) << ": " << e.reason;
    EXPECT_NE(e.reason.find(word), std::string::npos) << e.reason;
    const PsfChoice c = choose_psf(e, expected);
    EXPECT_TRUE(c.fallback);
    EXPECT_EQ(c.psf.source, PsfSource::Expected);
    EXPECT_NE(c.reason.find(to_string(status)), std::string::npos) << c.reason;
  }
};

TEST_F(FailureModes, GoodSyntheticTrackIsOk) {
  const auto frames = synthetic(test::FaultyMotion(plan.move), window.start - 0.2, window.end, 100);
  const MotionEstimate e = estimate_motion(frames, plan.move, window, geometry);
  ASSERT_TRUE(e.ok()) << e.reason;
  // With no fault the measured PSF is the expected one ...
  EXPECT_LT(psf_l1_distance(e.psf.kernel, expected.kernel), 0.02);
  // ... and the frames are consistent with the executed motion: the baseline is kept.
  const PsfChoice c = choose_psf(e, expected);
  EXPECT_TRUE(c.fallback);
  EXPECT_EQ(c.psf.source, PsfSource::Expected);
  EXPECT_NE(c.reason.find("consistent with executed motion"), std::string::npos) << c.reason;
  // A second camera cannot see the capture camera's trigger latency.
  EXPECT_NE(std::find(c.unobservable.begin(), c.unobservable.end(), "trigger latency"),
            c.unobservable.end());
  ASSERT_FALSE(e.t.empty());
  EXPECT_DOUBLE_EQ(e.t.front(), window.start);
  EXPECT_DOUBLE_EQ(e.t.back(), window.end);
}

TEST_F(FailureModes, TooFewFrames) {
  auto frames = synthetic(test::FaultyMotion(plan.move), window.start, window.end, 100);
  frames.resize(5);
  expect_fallback(estimate_motion(frames, plan.move, window, geometry), MotionStatus::TooFewFrames,
                  "too few frames");
  // Plenty of frames, but none in the exposure window.
  const auto before = synthetic(test::FaultyMotion(plan.move), 0.2, window.start - 0.05, 100);
  expect_fallback(estimate_motion(before, plan.move, window, geometry), MotionStatus::TooFewFrames,
                  "exposure window");
}

TEST_F(FailureModes, TrackingLost) {
  auto frames = synthetic(test::FaultyMotion(plan.move), window.start - 0.2, window.end, 100);
  for (size_t i = 0; i < frames.size(); i += 2) {
    frames[i].translation.ok = false;
    frames[i].translation.reason = "lost: ZNCC 0.3 < min_zncc 0.8";
  }
  expect_fallback(estimate_motion(frames, plan.move, window, geometry), MotionStatus::TrackingLost,
                  "ZNCC");
}

TEST_F(FailureModes, PoorFit) {
  auto frames = synthetic(test::FaultyMotion(plan.move), window.start - 0.2, window.end, 100);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> junk(-20, 20);
  for (auto& f : frames) f.translation.dx += junk(rng);  // tracking a wrong thing
  expect_fallback(estimate_motion(frames, plan.move, window, geometry), MotionStatus::PoorFit,
                  "residual RMS");
}

TEST_F(FailureModes, Textureless) {
  MotionSequence seq(TrackerOptions{});
  const cv::Mat flat(240, 320, CV_32F, cv::Scalar(0.4));
  for (int i = 0; i < 30; ++i) seq.add_frame(window.start + 0.01 * i, flat);
  expect_fallback(seq.estimate(plan.move, window, geometry), MotionStatus::Textureless,
                  "textureless");
}

TEST_F(FailureModes, InvalidInput) {
  const auto frames = synthetic(test::FaultyMotion(plan.move), window.start - 0.2, window.end, 100);
  ExposureWindow bad = window;
  bad.end = bad.start - 0.1;
  expect_fallback(estimate_motion(frames, plan.move, bad, geometry), MotionStatus::InvalidInput,
                  "exposure.end");
  expect_fallback(estimate_motion(frames, plan.move, window, ImageToStage{0.0, 0.0}),
                  MotionStatus::InvalidInput, "px_per_mm");
}

TEST(ImageToStage, SignConvention) {
  // Default 180 deg: content moving toward -columns means the carriage moved +x.
  const ImageToStage g{8.0, 180.0};
  EXPECT_NEAR(g.along_track_mm(-16.0, 0.0), 2.0, 1e-12);
  EXPECT_NEAR(g.cross_track_px(-16.0, 0.5), -0.5, 1e-12);
  const ImageToStage down{4.0, 90.0};  // content moves +rows per +x
  EXPECT_NEAR(down.along_track_mm(0.3, 8.0), 2.0, 1e-12);
}

TEST(PsfDistance, CentredAndBounded) {
  const cv::Mat a = (cv::Mat_<float>(1, 3) << 0.25f, 0.5f, 0.25f);
  const cv::Mat b = (cv::Mat_<float>(1, 5) << 0.f, 0.25f, 0.5f, 0.25f, 0.f);
  EXPECT_NEAR(psf_l1_distance(a, b), 0.0, 1e-7);
  const cv::Mat c = (cv::Mat_<float>(1, 5) << 1.f, 0.f, 0.f, 0.f, 0.f);
  EXPECT_NEAR(psf_l1_distance(a, c), 2.0, 1e-7);
  EXPECT_THROW(psf_l1_distance(cv::Mat(1, 2, CV_32F, cv::Scalar(0.5)), a), InvalidArgument);
}

// second_camera: the tracked pixels are the tracking camera's (here 16 px/mm at 90 deg, rows),
// the PSF the capture camera's (8 px/mm at 180 deg). Converting with the capture camera's scale
// would read every displacement 2x too long: a fitted scale of 2 and a PSF twice as wide.
TEST(MotionEstimate, SecondCameraPixelsUseTheTrackingCamerasScaleAndThePsfTheCaptureCameras) {
  const CapturePlan plan = test::lab_plan();
  const ExposureWindow window{plan.exposure_start, plan.exposure_end, plan.request.x_eps};
  const ImageToStage tracking{16.0, 90.0}, capture{kPxPerMm, kAngle};
  const test::FaultyMotion m(plan.move);
  std::vector<TrackedFrame> frames;
  const double t0 = window.start - 0.2, ref = m.x(t0);
  for (double t = t0; t <= window.end + 0.1; t += 0.005) {
    TrackedFrame f;
    f.t = t;
    f.translation.ok = true;
    f.translation.dy = tracking.px_per_mm * (m.x(t) - ref);  // content moves +rows per +x
    frames.push_back(f);
  }
  const MotionEstimate e = estimate_motion(frames, plan.move, window, StreamGeometry{tracking, capture});
  ASSERT_TRUE(e.ok()) << e.reason;
  EXPECT_NEAR(e.fit.scale, 1.0, 1e-3);
  EXPECT_LT(e.cross_track_rms_px, 1e-9);
  EXPECT_DOUBLE_EQ(e.psf.px_per_mm, capture.px_per_mm);
  EXPECT_DOUBLE_EQ(e.psf.angle_deg, capture.angle_deg);
  const Psf expected = psf_from_profile(*plan.profile, kPxPerMm, kAngle);
  EXPECT_LT(psf_l1_distance(e.psf.kernel, expected.kernel), 0.02);
  // The wrong camera's geometry shows: the tracked motion is not a stage motion at 8 px/mm, 90 deg.
  const MotionEstimate wrong = estimate_motion(frames, plan.move, window, StreamGeometry{ImageToStage{kPxPerMm, 90.0}, capture});
  ASSERT_TRUE(wrong.fitted);
  EXPECT_NEAR(wrong.fit.scale, 2.0, 0.01);
}

TEST(ImageToStage, NonSquarePixels) {
  // fx / Z = 8, fy / Z = 4 px/mm; at 90 deg one mm is 4 rows, at 0 deg 8 columns.
  const ImageToStage rows{8.0, 90.0, 4.0};
  EXPECT_NEAR(rows.along_track_mm(0.0, 8.0), 2.0, 1e-12);
  EXPECT_NEAR(rows.cross_track_px(-0.5, 8.0), 0.5, 1e-12);
  const ImageToStage cols{8.0, 0.0, 4.0};
  EXPECT_NEAR(cols.along_track_mm(16.0, 0.0), 2.0, 1e-12);
  EXPECT_THROW((ImageToStage{8.0, 0.0, -1.0}.validate()), InvalidArgument);
}

}  // namespace
}  // namespace erfinv_stage
