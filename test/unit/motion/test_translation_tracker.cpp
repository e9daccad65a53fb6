#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/motion/translation_tracker.hpp"
#include "shifted_frames.hpp"

namespace erfinv_stage {
namespace {

struct Truth {
  double dx, dy;
};

// A sequence that sweeps +-40 px along u (the stage axis) with a slow sub-pixel drift along v.
std::vector<Truth> sweep(int n) {
  std::vector<Truth> t;
  for (int i = 0; i < n; ++i) {
    const double s = static_cast<double>(i) / (n - 1);
    t.push_back({40.0 * std::sin(2 * M_PI * s) + 0.37 * s, 0.6 * std::sin(M_PI * s) - 0.21});
  }
  return t;
}

struct Case {
  std::string scene;
  TrackingMethod method;
  TemplateCost cost;
};

class TrackerAccuracy : public ::testing::TestWithParam<Case> {};

TEST_P(TrackerAccuracy, SubPixelRmsOnKnownShifts) {
  const Case c = GetParam();
  const cv::Mat scene = test::load_scene(c.scene);
  ASSERT_FALSE(scene.empty()) << c.scene;
  const int w = 320, h = 240;
  const double ox = (scene.cols - w) / 2.0, oy = (scene.rows - h) / 2.0;
  TrackerOptions opt;
  opt.method = c.method;
  opt.cost = c.cost;
  auto tracker = make_translation_tracker(opt);
  tracker->reset(test::shifted_frame(scene, w, h, ox, oy, 0, 0));
  double se = 0;
  int n = 0;
  int seed = 1;
  for (const Truth& t : sweep(41)) {
    // 1% read noise (about 2.5 grey levels), as a short-exposure frame has.
    const FrameTranslation r = tracker->track(
        test::with_noise(test::shifted_frame(scene, w, h, ox, oy, t.dx, t.dy), 0.01, ++seed));
    ASSERT_TRUE(r.ok) << r.reason << " at dx " << t.dx;
    se += (r.dx - t.dx) * (r.dx - t.dx) + (r.dy - t.dy) * (r.dy - t.dy);
    ++n;
  }
  const double rms = std::sqrt(se / n);
  RecordProperty("rms_px", std::to_string(rms));
  std::printf("%s %s: RMS %.4f px over %d frames, %d re-inits\n", c.scene.c_str(),
              to_string(c.method).c_str(), rms, n, tracker->reinitialisations());
  EXPECT_LE(rms, 0.05);
}

INSTANTIATE_TEST_SUITE_P(
    Scenes, TrackerAccuracy,
    ::testing::Values(Case{"Klimt/Klimt.png", TrackingMethod::Template, TemplateCost::Ssd},
                      Case{"Solvay/Solvay_conference_1927_Version2_640x440.png",
                           TrackingMethod::Template, TemplateCost::Ssd},
                      Case{"noise", TrackingMethod::Template, TemplateCost::Zncc},
                      Case{"Klimt/Klimt.png", TrackingMethod::Klt, TemplateCost::Ssd},
                      Case{"Solvay/Solvay_conference_1927_Version2_640x440.png",
                           TrackingMethod::Klt, TemplateCost::Ssd},
                      Case{"noise", TrackingMethod::Klt, TemplateCost::Ssd}));

TEST(TranslationTracker, TemplateReinitialisesAndChainsOverLongMotion) {
  // 150 px of motion in a 320 px frame: the template must be renewed, offsets chained.
  const cv::Mat scene = test::load_scene("Solvay/Solvay_conference_1927_Version2_1280x881.png");
  ASSERT_FALSE(scene.empty());
  TrackerOptions opt;
  auto tracker = make_translation_tracker(opt);
  tracker->reset(test::shifted_frame(scene, 320, 240, 400, 300, 0, 0));
  double worst = 0;
  for (int i = 1; i <= 60; ++i) {
    const double dx = -2.53 * i;
    const FrameTranslation r = tracker->track(test::shifted_frame(scene, 320, 240, 400, 300, dx, 0.1));
    ASSERT_TRUE(r.ok) << r.reason;
    worst = std::max(worst, std::hypot(r.dx - dx, r.dy - 0.1));
  }
  EXPECT_GE(tracker->reinitialisations(), 1);
  EXPECT_LT(worst, 0.15);
}

TEST(TranslationTracker, TexturelessReferenceIsRefused) {
  const cv::Mat flat(240, 320, CV_32F, cv::Scalar(0.5));
  for (TrackingMethod m : {TrackingMethod::Template, TrackingMethod::Klt}) {
    TrackerOptions opt;
    opt.method = m;
    auto tracker = make_translation_tracker(opt);
    try {
      tracker->reset(flat);
      FAIL() << "a flat reference was accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("textureless"), std::string::npos) << e.what();
    }
  }
}

TEST(TranslationTracker, LostFrameIsReportedNotGuessed) {
  const cv::Mat scene = test::load_scene("Klimt/Klimt.png");
  ASSERT_FALSE(scene.empty());
  const cv::Mat other = test::load_scene("noise");
  for (TrackingMethod m : {TrackingMethod::Template, TrackingMethod::Klt}) {
    TrackerOptions opt;
    opt.method = m;
    auto tracker = make_translation_tracker(opt);
    tracker->reset(test::shifted_frame(scene, 320, 240, 50, 50, 0, 0));
    // A different scene (e.g. an occluded or switched view) must not be tracked.
    const FrameTranslation r = tracker->track(test::shifted_frame(other, 320, 240, 50, 50, 0, 0));
    EXPECT_FALSE(r.ok) << to_string(m) << " tracked a foreign view to " << r.dx << ", " << r.dy;
    EXPECT_FALSE(r.reason.empty());
    // And a size mismatch is a clear reason, not an exception.
    const FrameTranslation s = tracker->track(cv::Mat(100, 100, CV_32F, cv::Scalar(0.2)));
    EXPECT_FALSE(s.ok);
    EXPECT_NE(s.reason.find("differs"), std::string::npos) << s.reason;
    // The track goes on after a lost frame.
    const FrameTranslation t = tracker->track(test::shifted_frame(scene, 320, 240, 50, 50, 1.25, 0));
    EXPECT_TRUE(t.ok) << t.reason;
    EXPECT_NEAR(t.dx, 1.25, 0.05);
  }
}

TEST(TranslationTracker, BadInputIsRejected) {
  TrackerOptions opt;
  EXPECT_THROW(make_translation_tracker(opt)->reset(cv::Mat()), InvalidArgument);
  opt.pyramid_levels = 0;
  EXPECT_THROW(make_translation_tracker(opt), InvalidArgument);
  EXPECT_THROW(tracking_method_from_string("sift"), std::invalid_argument);
  EXPECT_EQ(tracking_method_from_string("klt"), TrackingMethod::Klt);
}

}  // namespace
}  // namespace erfinv_stage
