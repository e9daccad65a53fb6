// MockStreamSlices: which stream frames the mock camera renders mid-move from the stage's motion
// slices. Every frame is handed out once, in order, as soon as the samples reach its exposure end
// (not later), and renders exactly as the same frame from the whole motion (the burst); a gap, a
// changed stamp or window, or a first slice too late stops the slices and the whole motion
// renders the rest on the same grid; pulse_train and span move never use them. MockCaptureEcho:
// the echo once, after both the exposure and the stream's last frame.
#include "erfinv_stage/ros/mock_stream_slices.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "erfinv_stage/imaging/capture_renderer.hpp"
#include "erfinv_stage/imaging/scene.hpp"
#include "erfinv_stage/ros/mock_capture_jobs.hpp"

using namespace erfinv_stage;

namespace {

constexpr double kDt = 0.001;   // s, the sample grid
constexpr int kSamples = 1001;  // 0 .. 1 s
constexpr double kStart = 0.4, kEnd = 0.5, kXeps = 66.0;  // the exposure at 66 .. 70 mm

// A pass at 40 mm/s with a wobble (so that neighbouring frames differ in their blur).
double x_at(int i) { return 50.0 + 40.0 * i * kDt + 0.05 * std::sin(i * 0.37); }

StageTrajectory whole(const std::string& id = "c") {
  StageTrajectory m;
  m.trajectory_id = id;
  m.header.stamp = ros::Time(1000, 0);
  m.spec.x_eps = kXeps;
  m.exposure_start = kStart;
  m.exposure_end = kEnd;
  for (int i = 0; i < kSamples; ++i) {
    m.t.push_back(i * kDt);
    m.x.push_back(x_at(i));
  }
  return m;
}

// Samples i0 .. i1 of the whole motion (both included), as the stage sends them.
StageTrajectory slice(int i0, int i1, const std::string& id = "c") {
  StageTrajectory m = whole(id);
  m.t.assign(m.t.begin() + i0, m.t.begin() + i1 + 1);
  m.x.assign(m.x.begin() + i0, m.x.begin() + i1 + 1);
  return m;
}

CaptureRenderSettings settings() {
  CaptureRenderSettings s;
  s.camera.sensor_width = 96;
  s.camera.sensor_height = 64;
  s.camera.bit_depth = 12;
  s.stream_rate = 200.0;
  s.stream_exposure = 0.004;  // long enough that a sample more or less changes the blur
  s.stream_margin = 0.05;
  TrackingCamera t;
  t.camera.sensor_width = 64;
  t.camera.sensor_height = 48;
  t.offset_along_mm = 1.0;
  t.offset_across_mm = 0.5;
  s.tracking = t;
  return s;
}

const cv::Mat& scene() {
  static const cv::Mat s = generate_scene("texture", cv::Size(900, 240), 3);
  return s;
}

constexpr std::size_t kFrames = 41;  // [0.35, 0.55] s at 200 Hz

// Sends slices of `step` samples every step (all, or up to sample `stop`), checking each batch.
struct Feed {
  std::vector<StreamBatch> batches;  // with frames
  std::vector<double> covered;       // the samples' end when each batch came
  std::size_t prepares = 0;          // batches without frames
};
Feed feed(MockStreamSlices& slices, int step, int stop = kSamples - 1, int skip_from = -1) {
  Feed f;
  for (int i0 = 0; i0 < stop; i0 += step) {
    const int i1 = std::min(i0 + step, stop);
    if (i0 == skip_from) continue;  // a lost slice
    if (auto b = slices.add_slice(slice(i0, i1))) {
      if (b->end == b->begin) {
        EXPECT_TRUE(f.batches.empty() && f.prepares == 0) << "a batch without frames after the first slice";
        EXPECT_FALSE(b->motion);
        ++f.prepares;
        continue;
      }
      f.batches.push_back(*b);
      f.covered.push_back(i1 * kDt);
    }
  }
  return f;
}

}  // namespace

TEST(MockStreamSlices, EveryFrameOnceInOrderAsSoonAsTheSamplesReachItsExposureEnd) {
  const CaptureRenderSettings s = settings();
  for (const int step : {1, 5, 37}) {
    MockStreamSlices slices(s, StreamMode::SecondCamera);
    const Feed f = feed(slices, step);
    ASSERT_FALSE(f.batches.empty()) << "step " << step;
    // The first slice (no frame due yet) prepares the scene.
    EXPECT_EQ(f.prepares, 1u) << "step " << step;
    std::size_t next = 0;
    for (std::size_t i = 0; i < f.batches.size(); ++i) {
      const StreamBatch& b = f.batches[i];
      EXPECT_EQ(b.begin, next) << "step " << step << ": a frame skipped or repeated";
      ASSERT_GT(b.end, b.begin);
      EXPECT_EQ(b.grid.count, kFrames);
      EXPECT_NEAR(b.grid.first, kStart - s.stream_margin, 1e-12);
      EXPECT_EQ(b.stamp, ros::Time(1000, 0));
      EXPECT_DOUBLE_EQ(b.x_ref, kXeps);
      EXPECT_FALSE(b.after_move);
      // Due: every frame's exposure end reached; not late: the next frame's is not.
      EXPECT_LE(b.grid.time(b.end - 1) + s.stream_exposure / 2, f.covered[i] + 1e-12);
      if (b.end < b.grid.count)
        EXPECT_GT(b.grid.time(b.end) + s.stream_exposure / 2, f.covered[i] - 1e-12);
      if (i > 0)  // and not handed out before it was due
        EXPECT_GT(b.grid.time(b.begin) + s.stream_exposure / 2, f.covered[i - 1] - 1e-12);
      EXPECT_EQ(b.complete, b.end == kFrames);
      next = b.end;
    }
    EXPECT_EQ(next, kFrames);
    EXPECT_TRUE(f.batches.back().complete);
    EXPECT_EQ(slices.handed_out("c"), kFrames);
    // The whole motion then has nothing left, and does not complete the stream a second time.
    const StreamRest rest = slices.close(whole());
    EXPECT_TRUE(rest.from_slices);
    EXPECT_EQ(rest.batch.begin, rest.batch.end);
    EXPECT_FALSE(rest.batch.complete);
    EXPECT_TRUE(rest.mismatch.empty()) << rest.mismatch;
    EXPECT_FALSE(slices.add_slice(slice(0, 5))) << "a slice after the whole motion";
  }
}

// The frames from slices are bit-identical to the burst: CaptureRenderer over the whole motion.
TEST(MockStreamSlices, FramesFromSlicesAreTheBurstsFrames) {
  const CaptureRenderSettings s = settings();
  MockStreamSlices slices(s, StreamMode::SecondCamera);
  const Feed f = feed(slices, 5);
  const StageTrajectory w = whole();
  const CaptureRenderer burst(scene(), s, SampledMotion(w.t, w.x), kStart, kEnd, kXeps, "c");
  const std::vector<double> times = burst.stream_times();
  ASSERT_EQ(times.size(), kFrames);
  const CaptureScene mid_move(scene(), s, kXeps, "c");
  cv::Mat a, b;
  std::size_t n = 0;
  for (const StreamBatch& batch : f.batches) {
    EXPECT_LT(batch.motion->t_end(), 0.6) << "only the samples around the frames";
    for (std::size_t k = batch.begin; k < batch.end; ++k, ++n) {
      EXPECT_EQ(batch.grid.time(k), times[k]);
      mid_move.stream_frame(*batch.motion, k, batch.grid.time(k), s.stream_exposure, a);
      burst.stream_frame(k, times[k], -1, b);
      ASSERT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << "frame " << k;
    }
  }
  EXPECT_EQ(n, kFrames);
  EXPECT_GT(cv::norm(a, burst.stream_frame(kFrames - 2, times[kFrames - 2]), cv::NORM_INF), 0.0)
      << "two frames alike: the comparison proves nothing";
}

TEST(MockStreamSlices, AGapStopsTheSlicesAndTheWholeMotionRendersTheRestOnTheSameGrid) {
  const CaptureRenderSettings s = settings();
  MockStreamSlices slices(s, StreamMode::SecondCamera);
  std::string stopped;
  std::size_t out = 0;
  for (int i0 = 0; i0 < 1000; i0 += 5) {
    if (i0 == 420) continue;  // lost: t 0.420 .. 0.425
    if (auto b = slices.add_slice(slice(i0, i0 + 5), &stopped)) {
      EXPECT_EQ(b->begin, out);
      out = b->end;
    }
    if (i0 == 425) {
      EXPECT_NE(stopped.find("gap"), std::string::npos) << stopped;
    }
  }
  EXPECT_EQ(out, 14u) << "the samples end at 0.42 s: frames 0.35 .. 0.415";
  const StreamRest rest = slices.close(whole());
  ASSERT_TRUE(rest.from_slices);
  EXPECT_TRUE(rest.batch.after_move);
  EXPECT_TRUE(rest.batch.complete);
  EXPECT_EQ(rest.batch.begin, out);
  EXPECT_EQ(rest.batch.end, kFrames);
  ASSERT_TRUE(rest.batch.motion);
  EXPECT_DOUBLE_EQ(rest.batch.motion->t_end(), 1.0);
  EXPECT_TRUE(rest.mismatch.empty()) << rest.mismatch;
}

TEST(MockStreamSlices, AChangedStampOrWindowStopsThem) {
  const CaptureRenderSettings s = settings();
  for (int what = 0; what < 3; ++what) {
    MockStreamSlices slices(s, StreamMode::SecondCamera);
    std::size_t out = 0;
    for (int i0 = 0; i0 < 450; i0 += 5)
      if (auto b = slices.add_slice(slice(i0, i0 + 5))) out = b->end;
    StageTrajectory bad = slice(450, 455);
    if (what == 0) bad.header.stamp += ros::Duration(0.001);
    if (what == 1) bad.exposure_end += 0.01;
    if (what == 2) bad.spec.x_eps += 1.0;
    std::string stopped;
    EXPECT_FALSE(slices.add_slice(bad, &stopped));
    EXPECT_FALSE(stopped.empty()) << what;
    EXPECT_FALSE(slices.add_slice(slice(455, 460))) << "stopped for good";
    const StreamRest rest = slices.close(whole());
    EXPECT_TRUE(rest.from_slices);
    EXPECT_EQ(rest.batch.begin, out);
    EXPECT_EQ(rest.batch.end, kFrames);
  }
}

TEST(MockStreamSlices, NotUsedWhereTheGridIsNotKnownFromTheSlices) {
  CaptureRenderSettings s = settings();
  {  // the first slice after the first frame's exposure: the rest is all from the whole motion
    MockStreamSlices slices(s, StreamMode::SecondCamera);
    std::string stopped;
    EXPECT_FALSE(slices.add_slice(slice(360, 365), &stopped));
    EXPECT_NE(stopped.find("first slice"), std::string::npos) << stopped;
    EXPECT_FALSE(slices.close(whole()).from_slices);
  }
  {  // pulse_train: frames on the trigger's pulses
    MockStreamSlices slices(s, StreamMode::PulseTrain);
    std::string stopped;
    EXPECT_FALSE(feed(slices, 5).batches.size());
    EXPECT_FALSE(slices.close(whole()).from_slices);
  }
  {  // span move: the grid starts at the motion's start
    s.stream_span = StreamSpan::Move;
    MockStreamSlices slices(s, StreamMode::SecondCamera);
    EXPECT_FALSE(feed(slices, 5).batches.size());
    EXPECT_FALSE(slices.close(whole()).from_slices);
  }
  {  // no slice: the burst
    MockStreamSlices slices(settings(), StreamMode::SecondCamera);
    EXPECT_FALSE(slices.close(whole()).from_slices);
  }
}

TEST(MockStreamSlices, AMoveEndingInTheMarginEndsTheStreamWithTheWholeMotion) {
  MockStreamSlices slices(settings(), StreamMode::SecondCamera);
  const Feed f = feed(slices, 5, 520);  // the move ends at 0.52 s, in the window's margin
  ASSERT_FALSE(f.batches.empty());
  EXPECT_FALSE(f.batches.back().complete);
  StageTrajectory w = whole();
  w.t.resize(521);
  w.x.resize(521);
  const StreamRest rest = slices.close(w);
  ASSERT_TRUE(rest.from_slices);
  EXPECT_TRUE(rest.batch.complete);
  EXPECT_EQ(rest.batch.end, 35u) << "0.35 .. 0.52 s, as the burst over that motion";
  const CaptureRenderer burst(scene(), settings(), SampledMotion(w.t, w.x), kStart, kEnd, kXeps, "c");
  EXPECT_EQ(burst.stream_times().size(), 35u);
}

TEST(MockStreamSlices, AWholeMotionOtherThanTheSlicesIsReported) {
  MockStreamSlices slices(settings(), StreamMode::SecondCamera);
  feed(slices, 5, 450);
  StageTrajectory w = whole();
  w.x[300] += 1e-6;
  const StreamRest rest = slices.close(w);
  EXPECT_NE(rest.mismatch.find("differs"), std::string::npos) << rest.mismatch;
  EXPECT_EQ(rest.batch.end, kFrames) << "the rest still comes";
}

TEST(MockCaptureEcho, OnceAfterTheExposureAndTheStreamInEitherOrder) {
  MockCaptureEcho echo;
  ExposureEvent ev;
  ev.trajectory_id = "a";
  EXPECT_FALSE(echo.exposure_out(ev));
  const auto first = echo.stream_out("a");
  ASSERT_TRUE(first);
  EXPECT_EQ(first->trajectory_id, "a");
  EXPECT_FALSE(echo.stream_out("b"));
  ev.trajectory_id = "b";
  EXPECT_TRUE(echo.exposure_out(ev));
  EXPECT_FALSE(echo.exposure_out(ev)) << "once";
}
