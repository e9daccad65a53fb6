// MockCaptureJobs: the long exposure is rendered from the first motion that comes with the event
// (the early one mid-move), the stream once the whole move's motion is there; each once.
#include "erfinv_stage/ros/mock_capture_jobs.hpp"

#include <gtest/gtest.h>

using namespace erfinv_stage;

namespace {

ExposureEvent event(const std::string& id) {
  ExposureEvent e;
  e.trajectory_id = id;
  return e;
}

StageTrajectory motion(const std::string& id, double t_last) {
  StageTrajectory m;
  m.trajectory_id = id;
  m.t = {0.0, t_last};
  return m;
}

}  // namespace

TEST(MockCaptureJobs, TheExposureGoesFirstFromTheEarlyMotionThenTheStreamFromTheWhole) {
  MockCaptureJobs jobs;
  EXPECT_FALSE(jobs.add_exposure(event("a")));
  EXPECT_EQ(jobs.exposures_waiting(), 1u);
  const auto first = jobs.add_exposed_motion(motion("a", 0.6));
  ASSERT_TRUE(first);
  ASSERT_TRUE(first->exposure_motion);
  EXPECT_DOUBLE_EQ(first->exposure_motion->t.back(), 0.6);
  EXPECT_FALSE(first->stream_motion) << "the stream needs the whole move";
  EXPECT_EQ(jobs.exposures_waiting(), 0u);
  const auto second = jobs.add_motion(motion("a", 1.5));
  ASSERT_TRUE(second);
  EXPECT_FALSE(second->exposure_motion) << "the exposure was rendered already";
  ASSERT_TRUE(second->stream_motion);
  EXPECT_DOUBLE_EQ(second->stream_motion->t.back(), 1.5);
  // Late or repeated halves of a finished capture render nothing.
  EXPECT_FALSE(jobs.add_exposed_motion(motion("a", 0.6)));
  EXPECT_FALSE(jobs.add_exposure(event("a")));
  EXPECT_FALSE(jobs.add_motion(motion("a", 1.5)));
}

TEST(MockCaptureJobs, TheEventMayComeLastAndTheWholeMotionAloneDoesEverything) {
  MockCaptureJobs jobs;
  EXPECT_FALSE(jobs.add_exposed_motion(motion("b", 0.6)));
  EXPECT_EQ(jobs.motions_waiting(), 1u);
  const auto job = jobs.add_exposure(event("b"));
  ASSERT_TRUE(job);
  EXPECT_TRUE(job->exposure_motion);
  EXPECT_FALSE(job->stream_motion);

  // Without an early motion (a driver that sends none), one job does both, exposure first.
  EXPECT_FALSE(jobs.add_motion(motion("c", 1.5)));
  const auto all = jobs.add_exposure(event("c"));
  ASSERT_TRUE(all);
  ASSERT_TRUE(all->exposure_motion);
  ASSERT_TRUE(all->stream_motion);
  EXPECT_EQ(all->exposure_motion, all->stream_motion);
  // An early motion after the whole one: the capture is done, nothing more.
  EXPECT_FALSE(jobs.add_exposed_motion(motion("c", 0.6)));
}

TEST(MockCaptureJobs, UnfinishedCapturesAreBounded) {
  MockCaptureJobs jobs(2);
  jobs.add_exposure(event("x"));
  jobs.add_exposure(event("y"));
  jobs.add_exposure(event("z"));  // x is forgotten
  EXPECT_EQ(jobs.exposures_waiting(), 2u);
  EXPECT_FALSE(jobs.add_motion(motion("x", 1.0))) << "x's event was dropped";
  EXPECT_TRUE(jobs.add_motion(motion("z", 1.0)));
}
