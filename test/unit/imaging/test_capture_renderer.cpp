// CaptureRenderer: what the mock camera renders for one capture. The stream's frame times (rate,
// span, margin, clipped to the move), the exposure centre x_ref, the long exposure as
// render_fast + noise + quantize with the capture's own seed, and refusals (an exposure off the
// samples or the scene; a stream off the scene while the exposure is fine).
#include "erfinv_stage/imaging/capture_renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "erfinv_stage/imaging/scene.hpp"

namespace erfinv_stage {
namespace {

// A constant-speed pass, 40 mm/s, over 50 .. 70 mm in 0.5 s (t 0 .. 0.5).
SampledMotion pass() {
  std::vector<double> t, x;
  for (int i = 0; i <= 500; ++i) {
    t.push_back(i * 0.001);
    x.push_back(50.0 + 40.0 * t.back());
  }
  return SampledMotion(t, x);
}

CaptureRenderSettings settings() {
  CaptureRenderSettings s;
  s.camera.sensor_width = 96;
  s.camera.sensor_height = 64;
  s.camera.bit_depth = 12;
  s.stream_rate = 100.0;
  s.stream_exposure = 0.002;
  s.stream_margin = 0.05;
  return s;
}

const cv::Mat& scene() {
  static const cv::Mat s = generate_scene("texture", cv::Size(600, 200), 3);
  return s;
}

TEST(CaptureRenderer, StreamTimesFollowRateSpanAndMargin) {
  CaptureRenderSettings s = settings();
  const CaptureRenderer window(scene(), s, pass(), 0.2, 0.3, 60.0, "id");
  const std::vector<double> w = window.stream_times();
  ASSERT_EQ(w.size(), 21u);  // [0.15, 0.35] at 100 Hz, both ends
  EXPECT_NEAR(w.front(), 0.15, 1e-12);
  EXPECT_NEAR(w.back(), 0.35, 1e-9);
  s.stream_span = StreamSpan::Move;
  const std::vector<double> m = CaptureRenderer(scene(), s, pass(), 0.2, 0.3, 60.0, "id").stream_times();
  ASSERT_EQ(m.size(), 51u);  // the whole move, 0 .. 0.5 s
  EXPECT_NEAR(m.front(), 0.0, 1e-12);
  s.stream_span = StreamSpan::Window;
  s.stream_margin = 1.0;  // clipped to the move
  EXPECT_EQ(CaptureRenderer(scene(), s, pass(), 0.2, 0.3, 60.0, "id").stream_times().size(), 51u);
  s.stream_enabled = false;
  EXPECT_TRUE(CaptureRenderer(scene(), s, pass(), 0.2, 0.3, 60.0, "id").stream_times().empty());
}

TEST(CaptureRenderer, CentredOnThePlansXepsAlways) {
  const CaptureRenderer on(scene(), settings(), pass(), 0.2, 0.3, 60.0, "id");
  EXPECT_DOUBLE_EQ(on.x_ref(), 60.0);
  EXPECT_NEAR(on.exposure_range().first, 58.0, 1e-9);
  EXPECT_NEAR(on.exposure_range().second, 62.0, 1e-9);
  // x_eps outside what the exposure sees (a fault): still x_eps, known before the move, so the
  // stream before the exposure and the exposure see one world. The PSF is then off-centre (all
  // mass at +3 .. +7 mm from x_eps), the exposure is K (x) view(x_eps) and the latent view(x_eps).
  const CaptureRenderSettings s = settings();
  const CaptureRenderer off(scene(), s, pass(), 0.2, 0.3, 55.0, "id");
  EXPECT_DOUBLE_EQ(off.x_ref(), 55.0);
  const ExposureRenderer renderer(scene(), s.camera, 55.0);
  EXPECT_EQ(cv::norm(off.latent(), renderer.view(55.0), cv::NORM_INF), 0.0);
  const Psf k = renderer.psf(pass(), 0.2, 0.3, 55.0);
  const cv::Mat expected = quantize(apply_noise(renderer.render_fast(pass(), 0.2, 0.3, 55.0), s.noise,
                                                derive_seed(off.scene().seed(), 0)), s.camera.bit_depth);
  EXPECT_EQ(cv::norm(off.exposure(), expected, cv::NORM_INF), 0.0);
  EXPECT_GT(k.kernel.cols, 2 * 3 * 8) << "the kernel reaches the off-centre motion";
  // The stream frames are those of the same scene: centred on 55, not on the mid position 60
  // (same id, same noise: only the scene's place differs).
  EXPECT_GT(cv::norm(on.stream_frame(0, 0.25, 0.0), off.stream_frame(0, 0.25, 0.0), cv::NORM_INF), 0.05);
}

// The stream grid: the same frames from the whole motion and from a motion cut short, and clipped.
TEST(CaptureRenderer, StreamGridIsKnownBeforeTheMoveEnds) {
  CaptureRenderSettings s = settings();
  const StreamGrid whole = CaptureRenderer(scene(), s, pass(), 0.2, 0.3, 60.0, "id").stream_grid();
  const StreamGrid open = stream_grid(s, 0.0, INFINITY, 0.2, 0.3);
  EXPECT_EQ(whole.count, 21u);
  EXPECT_EQ(open.count, whole.count);
  EXPECT_EQ(open.first, whole.first);
  EXPECT_EQ(open.clipped(0.3).count, 16u);   // 0.15 .. 0.30
  EXPECT_EQ(open.clipped(10.0).count, 21u);  // never grows
  EXPECT_EQ(open.clipped(0.1).count, 0u);
  s.stream_enabled = false;
  EXPECT_EQ(stream_grid(s, 0.0, 0.5, 0.2, 0.3).count, 0u);
}

TEST(CaptureRenderer, ExposureIsRenderFastWithNoiseAndQuantization) {
  const CaptureRenderSettings s = settings();
  const CaptureRenderer capture(scene(), s, pass(), 0.2, 0.3, 60.0, "capture-7");
  const ExposureRenderer renderer(scene(), s.camera, 60.0);
  const std::uint64_t seed = derive_seed(s.seed, std::hash<std::string>()("capture-7"));
  const cv::Mat expected = quantize(
      apply_noise(renderer.render_fast(pass(), 0.2, 0.3, 60.0), s.noise, derive_seed(seed, 0)),
      s.camera.bit_depth);
  EXPECT_EQ(cv::norm(capture.exposure(), expected, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(capture.latent(), renderer.view(60.0), cv::NORM_INF), 0.0);
  const cv::Mat frame = quantize(apply_noise(renderer.render_short(pass(), 0.25, s.stream_exposure),
                                             s.stream_noise, derive_seed(seed, 3 + 1)),
                                 s.camera.bit_depth);
  EXPECT_EQ(cv::norm(capture.stream_frame(3, 0.25), frame, cv::NORM_INF), 0.0);
}

TEST(CaptureRenderer, SameIdSameNoiseOtherIdOtherNoise) {
  const CaptureRenderer a(scene(), settings(), pass(), 0.2, 0.3, 60.0, "a");
  const CaptureRenderer a2(scene(), settings(), pass(), 0.2, 0.3, 60.0, "a");
  const CaptureRenderer b(scene(), settings(), pass(), 0.2, 0.3, 60.0, "b");
  EXPECT_EQ(cv::norm(a.exposure(), a2.exposure(), cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a.exposure(), b.exposure(), cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a.stream_frame(0, 0.2), a.stream_frame(1, 0.2), cv::NORM_INF), 0.0)
      << "two frames share their noise";
}

TEST(CaptureRenderer, ReferenceModeAgreesWithFast) {
  CaptureRenderSettings s = settings();
  s.noise = NoiseModel{};
  const cv::Mat fast = CaptureRenderer(scene(), s, pass(), 0.2, 0.3, 60.0, "id").exposure();
  s.render_mode = RenderMode::Reference;
  const cv::Mat ref = CaptureRenderer(scene(), s, pass(), 0.2, 0.3, 60.0, "id").exposure();
  EXPECT_LT(cv::norm(fast, ref, cv::NORM_L2) / std::sqrt(static_cast<double>(fast.total())), 2e-3);
}

TEST(CaptureRenderer, RefusesExposuresOffTheSamplesOrTheScene) {
  const CaptureRenderSettings s = settings();
  EXPECT_THROW(CaptureRenderer(scene(), s, pass(), 0.3, 0.3, 60.0, "id"), InvalidArgument);
  EXPECT_THROW(CaptureRenderer(scene(), s, pass(), 0.4, 0.6, 60.0, "id"), InvalidArgument);
  EXPECT_THROW(CaptureRenderer(scene(), s, pass(), NAN, 0.3, 60.0, "id"), InvalidArgument);
  // The scene fixed in the world far from the motion: the exposure leaves it.
  CaptureRenderSettings fixed = s;
  fixed.center_scene_on_exposure = false;
  fixed.scene_center_x = 0.0;
  EXPECT_THROW(CaptureRenderer(scene(), fixed, pass(), 0.2, 0.3, 60.0, "id"), InvalidArgument);
}

TEST(CaptureRenderer, AStreamOffTheSceneIsRefusedButTheExposureIsNot) {
  CaptureRenderSettings s = settings();
  s.stream_span = StreamSpan::Move;  // 20 mm = 160 px of motion on a 600 px scene
  const cv::Mat narrow = generate_scene("texture", cv::Size(96 + 60, 64 + 10), 3);
  const CaptureRenderer capture(narrow, s, pass(), 0.24, 0.26, 60.0, "id");  // 0.8 mm: 6.4 px
  EXPECT_THROW(capture.stream_times(), InvalidArgument);
  EXPECT_FALSE(capture.exposure().empty());
}

TEST(CaptureRenderer, BadSettingsAreRefusedByName) {
  CaptureRenderSettings s = settings();
  s.stream_exposure = 0.02;  // > 1 / 100 Hz
  try {
    s.validate();
    FAIL() << "stream_exposure > 1 / stream_rate accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.parameter(), "stream_exposure");
  }
  s = settings();
  s.camera.bit_depth = 10;
  EXPECT_THROW(CaptureRenderer(scene(), s, pass(), 0.2, 0.3, 60.0, "id"), InvalidArgument);
  EXPECT_THROW(render_mode_from_string("slow"), InvalidArgument);
  EXPECT_THROW(stream_span_from_string("all"), InvalidArgument);
  EXPECT_EQ(render_mode_from_string(to_string(RenderMode::Reference)), RenderMode::Reference);
  EXPECT_EQ(stream_span_from_string(to_string(StreamSpan::Move)), StreamSpan::Move);
}

}  // namespace
}  // namespace erfinv_stage

namespace erfinv_stage {
namespace {

// second_camera: the stream comes from the tracking camera (its sensor, bit depth and view), the
// exposure and latent view stay the capture camera's; its footprint bounds the stream span.
TEST(CaptureRenderer, WithATrackingCameraTheStreamIsItsView) {
  CaptureRenderSettings s = settings();
  TrackingCamera t;
  t.camera.focal_length_px = 2160;  // 12 px/mm at 180 mm
  t.camera.working_distance_mm = 180;
  t.camera.sensor_width = 60;
  t.camera.sensor_height = 40;
  t.camera.bit_depth = 8;
  t.offset_along_mm = 1.0;
  t.offset_across_mm = 0.5;
  s.tracking = t;
  const CaptureRenderer capture(scene(), s, pass(), 0.2, 0.3, 60.0, "capture-7");
  EXPECT_EQ(capture.stream_camera().sensor_width, 60);
  const cv::Mat frame = capture.stream_frame(3, 0.25);
  EXPECT_EQ(frame.cols, 60);
  EXPECT_EQ(frame.rows, 40);
  // Its own view, noise and quantization (8 bit).
  const TrackingRenderer view(scene(), s.camera, t, 60.0);
  const std::uint64_t seed = derive_seed(s.seed, std::hash<std::string>()("capture-7"));
  const cv::Mat expected = quantize(apply_noise(view.render_short(pass(), 0.25, s.stream_exposure),
                                                s.stream_noise, derive_seed(seed, 3 + 1)), 8);
  EXPECT_EQ(cv::norm(frame, expected, cv::NORM_INF), 0.0);
  // The capture camera's images are unchanged by it.
  CaptureRenderSettings alone = settings();
  const CaptureRenderer without(scene(), alone, pass(), 0.2, 0.3, 60.0, "capture-7");
  EXPECT_EQ(cv::norm(capture.exposure(), without.exposure(), cv::NORM_INF), 0.0);
  EXPECT_EQ(capture.latent().cols, 96);
  // Mounted far ahead: its footprint leaves the scene, the stream is refused naming it.
  s.tracking->offset_along_mm = 40;  // 320 px: past the 600 px scene's edge
  const CaptureRenderer far(scene(), s, pass(), 0.2, 0.3, 60.0, "id");
  try {
    far.stream_times();
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("tracking camera"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(far.exposure());
}

// The nodelet's path: a capture's stream rendered, noised and quantized into one reused buffer
// gives every frame exactly as stream_frame's own (the noise of frame k is seeded by k alone).
TEST(CaptureRenderer, StreamFramesIntoOneBufferAreTheFramesThemselves) {
  CaptureRenderSettings s = settings();
  s.stream_noise = NoiseModel{2000.0, 0.004};
  for (const bool tracking : {false, true}) {
    if (tracking) {  // a small one: 60 x 40 at 16 px/mm
      s.tracking = TrackingCamera{};
      s.tracking->camera.sensor_width = 60;
      s.tracking->camera.sensor_height = 40;
      s.tracking->offset_along_mm = 1.0;
    }
    const CaptureRenderer capture(scene(), s, pass(), 0.2, 0.3, 60.0, "capture-9");
    const std::vector<double> times = capture.stream_times();
    cv::Mat buffer;
    for (std::size_t k = 0; k < times.size(); ++k) {
      capture.stream_frame(k, times[k], -1, buffer);
      ASSERT_EQ(cv::norm(buffer, capture.stream_frame(k, times[k]), cv::NORM_INF), 0.0)
          << "frame " << k << (tracking ? " (tracking camera)" : "");
    }
  }
}

}  // namespace
}  // namespace erfinv_stage
