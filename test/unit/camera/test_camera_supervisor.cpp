// CameraSupervisor on Aravis's GigE Vision fake camera, run in this process on 127.0.0.1 (the
// real network path: GVCP control, GVSP stream, heartbeat). It honours software triggers (the
// in-library Fake does not), and it can vanish: destroying it is a camera that stops answering.
#include <arv.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "erfinv_stage/camera/camera_supervisor.hpp"
#include "erfinv_stage/core/errors.hpp"

using namespace erfinv_stage;
using Clock = std::chrono::steady_clock;

namespace {

ArvGvFakeCamera* start_gv_fake() {
  ArvGvFakeCamera* fake = arv_gv_fake_camera_new("127.0.0.1", "SUPERVISOR1");
  for (int i = 0; i < 100 && !arv_gv_fake_camera_is_running(fake); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return fake;
}

template <class Pred>
double wait_for(Pred pred, double timeout_s) {
  const auto t0 = Clock::now();
  while (!pred()) {
    if (std::chrono::duration<double>(Clock::now() - t0).count() > timeout_s) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

CameraSupervisor::Options gv_options() {
  CameraSupervisor::Options o;
  o.config.camera_id = "127.0.0.1";
  o.config.exposure_mode = "";
  o.config.width = 128;
  o.config.height = 96;
  o.config.trigger_source = "Software";
  o.config.buffer_count = 4;
  o.reconnect_period_s = 0.2;
  o.health_period_s = 0.2;
  return o;
}

}  // namespace

TEST(CameraSupervisor, SoftwareTriggersLossAndRecovery) {
  ArvGvFakeCamera* fake = start_gv_fake();
  ASSERT_TRUE(arv_gv_fake_camera_is_running(fake)) << "the GigE fake could not bind 127.0.0.1:3956";
  std::atomic<int> frames{0};
  std::atomic<int> lost_events{0};
  // The supervisor closes its camera before the fake goes (a gone camera takes seconds).
  std::unique_ptr<ArvGvFakeCamera, void (*)(ArvGvFakeCamera*)> owner(
      nullptr, [](ArvGvFakeCamera* f) { g_object_unref(f); });
  CameraSupervisor sup(
      gv_options(), [&](const FrameView& f) {
        EXPECT_EQ(f.width, 128u);
        ++frames;
      },
      [&](const CameraStatus& s) { lost_events += s.state == CameraState::kLost; });
  sup.start();
  ASSERT_EQ(sup.status().state, CameraState::kStreaming) << sup.status().reason;
  EXPECT_EQ(sup.status().camera.protocol, "GigEVision");
  // Never Aravis's AF_PACKET ring (its default as root): stray packets it takes in before its
  // filter is set make a connected camera stream nothing (AravisCamera::start).
  EXPECT_EQ(sup.status().camera.stream_receiver, "udp socket");
  EXPECT_EQ(sup.status().settings.trigger_source, "Software");

  // Exactly as many frames as triggers.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(frames.load(), 0) << "frames without a trigger";
  for (int i = 0; i < 3; ++i) {
    sup.software_trigger();
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
  }
  EXPECT_GE(wait_for([&] { return frames.load() >= 3; }, 5.0), 0.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(frames.load(), 3);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // a health round: counters
  EXPECT_EQ(sup.status().counters.completed, 3u);
  EXPECT_EQ(sup.status().counters.incomplete, 0u) << sup.status().counters.last_incomplete;

  // The camera stops answering: lost, with the reason, and nothing else breaks.
  g_object_unref(fake);
  fake = nullptr;
  const double t_lost = wait_for([&] { return sup.status().state == CameraState::kLost; }, 15.0);
  ASSERT_GE(t_lost, 0.0) << "loss not seen: " << sup.status().reason;
  std::printf("[ measured ] loss seen %.2f s after the GigE fake vanished: %s\n", t_lost,
              sup.status().reason.c_str());
  EXPECT_EQ(lost_events.load(), 1);
  sup.software_trigger();  // dropped quietly while lost
  EXPECT_NE(sup.status().reason.find("read_register timeout"), std::string::npos);

  // It comes back: reconnected and configured again; triggers work again.
  fake = start_gv_fake();
  owner.reset(fake);
  ASSERT_TRUE(arv_gv_fake_camera_is_running(fake));
  const double t_back = wait_for([&] { return sup.status().state == CameraState::kStreaming; }, 15.0);
  ASSERT_GE(t_back, 0.0) << sup.status().reason << " / " << sup.status().retry_error;
  // Most of it is Aravis tearing the gone device down (GVCP timeouts of 5 x 500 ms each).
  std::printf("[ measured ] reconnected %.2f s after the GigE fake came back\n", t_back);
  EXPECT_EQ(sup.status().connects, 2u);
  EXPECT_EQ(sup.status().losses, 1u);
  const int before = frames.load();
  sup.software_trigger();
  EXPECT_GE(wait_for([&] { return frames.load() == before + 1; }, 5.0), 0.0);
}

// A camera that is not there at start is not a start-up error: the supervisor keeps trying and
// says why (the cameras found); a refused configuration is one.
TEST(CameraSupervisor, AbsentAtStartAndRefusedConfiguration) {
  enable_fake_interface();
  CameraSupervisor::Options o = gv_options();
  o.config.camera_id = "No-Such-Camera";
  CameraSupervisor absent(o, [](const FrameView&) {}, nullptr);
  EXPECT_NO_THROW(absent.start());
  EXPECT_EQ(absent.status().state, CameraState::kConnecting);
  EXPECT_NE(absent.status().reason.find("cameras found: 'Fake_1'"), std::string::npos)
      << absent.status().reason;

  o.config.camera_id = "Fake_1";
  o.config.pixel_format = "Mono12";
  CameraSupervisor refused(o, [](const FrameView&) {}, nullptr);
  EXPECT_THROW(refused.start(), InvalidArgument);
  EXPECT_EQ(refused.status().state, CameraState::kRefused);
}
