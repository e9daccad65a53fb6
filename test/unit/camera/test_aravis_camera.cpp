// AravisCamera against Aravis's in-library Fake camera (Fake_1, 512 x 512; its feature XML is
// arv-fake-camera.xml: PixelFormat Mono8/Mono16/RGB8/Bayer, ExposureTimeAbs [10, 1e7] us,
// GainRaw [0, 10], TriggerSource Line0/Software, no ExposureMode, no DeviceTemperature).
// The Fake's stream ignores software triggers (it streams at 25 Hz in trigger mode too), so
// trigger counting is tested on the GigE Vision fake (test_camera_supervisor.cpp).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <thread>
#include <vector>

#include "erfinv_stage/camera/aravis_camera.hpp"
#include "erfinv_stage/core/errors.hpp"

using namespace erfinv_stage;

namespace {

CameraConfig fake_config() {
  CameraConfig c;
  c.camera_id = "Fake_1";
  c.exposure_mode = "";  // the Fake has no ExposureMode
  c.trigger_mode = "Off";
  c.trigger_source = "Software";
  c.buffer_count = 4;
  return c;
}

std::string refusal(const CameraConfig& c) {
  AravisCamera cam("Fake_1");
  try {
    cam.configure(c);
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "(accepted)";
}

struct FakeInterface : ::testing::Test {
  static void SetUpTestSuite() { enable_fake_interface(); }
};

}  // namespace

TEST_F(FakeInterface, ListsTheFakeCamera) {
  const auto cams = list_cameras();
  bool found = false;
  for (const auto& c : cams) found = found || (c.id == "Fake_1" && c.serial == "1");
  EXPECT_TRUE(found) << describe(cams);
}

TEST_F(FakeInterface, NotFoundListsTheCamerasFound) {
  try {
    AravisCamera cam("Nonexistent-Camera-42");
    FAIL() << "opened a camera that does not exist";
  } catch (const CameraNotFound& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("camera 'Nonexistent-Camera-42' not found"), std::string::npos) << m;
    EXPECT_NE(m.find("cameras found: 'Fake_1' (Aravis Fake, serial 1, Fake"), std::string::npos) << m;
  }
}

TEST_F(FakeInterface, OpensBySerial) {
  AravisCamera cam("1");
  EXPECT_EQ(cam.description().id, "Fake_1");
  EXPECT_EQ(cam.description().serial, "1");
  EXPECT_EQ(cam.description().protocol, "Fake");
}

TEST_F(FakeInterface, ConfiguresAndReadsBack) {
  AravisCamera cam("Fake_1");
  CameraConfig c = fake_config();
  c.width = 256;
  c.height = 128;
  c.offset_x = 10;
  c.offset_y = 20;
  c.exposure_time_us = 5000;
  c.gain = 2;
  c.trigger_mode = "On";
  const AppliedSettings a = cam.configure(c);
  EXPECT_EQ(a.pixel_format, "Mono8");
  EXPECT_EQ(a.encoding, "mono8");
  EXPECT_EQ(a.width, 256);
  EXPECT_EQ(a.height, 128);
  EXPECT_EQ(a.offset_x, 10);
  EXPECT_EQ(a.offset_y, 20);
  EXPECT_EQ(a.exposure.name, "ExposureTimeAbs");
  EXPECT_DOUBLE_EQ(a.exposure_time_us, 5000);
  EXPECT_EQ(a.gain.name, "GainRaw");
  EXPECT_DOUBLE_EQ(a.gain_value, 2);
  EXPECT_EQ(a.trigger_mode, "On");
  EXPECT_EQ(a.trigger_source, "Software");
  EXPECT_EQ(a.exposure_mode, "");
  EXPECT_DOUBLE_EQ(cam.set_exposure_time_us(20000), 20000);
  EXPECT_THROW(cam.set_gain(11), InvalidArgument);
  // Width 0: the largest at the offset (the Fake's sensor is 2048 wide).
  c.width = 0;
  c.offset_x = 12;
  EXPECT_EQ(cam.configure(c).width, 2048 - 12);
}

TEST_F(FakeInterface, RefusedValuesNameFeatureValueAndWhatIsAllowed) {
  CameraConfig c = fake_config();
  c.pixel_format = "Mono12";
  const std::string m = refusal(c);
  EXPECT_NE(m.find("camera feature PixelFormat = 'Mono12' is invalid: the camera allows one of"),
            std::string::npos) << m;
  EXPECT_NE(m.find("Mono8"), std::string::npos) << m;
  EXPECT_NE(m.find("Mono16"), std::string::npos) << m;

  c = fake_config();
  c.exposure_mode = "TriggerWidth";
  EXPECT_EQ(refusal(c),
            "camera feature ExposureMode = 'TriggerWidth' is invalid: the camera has no feature "
            "ExposureMode");
  c = fake_config();
  c.exposure_time_us = 2;
  EXPECT_EQ(refusal(c), "camera feature ExposureTimeAbs = 2 is invalid: the camera allows [10, 10000000]");
  c = fake_config();
  c.width = 5000;
  EXPECT_NE(refusal(c).find("camera feature Width = 5000 is invalid: the camera allows [1, "),
            std::string::npos);
  c = fake_config();
  c.trigger_source = "Line3";
  EXPECT_EQ(refusal(c),
            "camera feature TriggerSource = 'Line3' is invalid: the camera allows one of Line0, Software");
  c = fake_config();
  c.gain = 2.5;
  EXPECT_NE(refusal(c).find("camera feature GainRaw = 2.5 is invalid"), std::string::npos);
}

TEST_F(FakeInterface, StreamsFramesOfTheConfiguredSize) {
  AravisCamera cam("Fake_1");
  CameraConfig c = fake_config();
  c.width = 64;
  c.height = 48;
  c.pixel_format = "Mono16";
  cam.configure(c);
  std::mutex m;
  std::vector<FrameView> frames;
  std::vector<std::vector<std::uint8_t>> pixels;
  cam.start(4, [&](const FrameView& f) {
    std::vector<std::uint8_t> px(f.width * f.height * f.bytes_per_pixel);
    copy_pixels(f, px.data());
    std::lock_guard<std::mutex> lock(m);
    frames.push_back(f);
    pixels.push_back(std::move(px));
  });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (std::chrono::steady_clock::now() < deadline) {
    {
      std::lock_guard<std::mutex> lock(m);
      if (frames.size() >= 5) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  cam.stop();
  ASSERT_GE(frames.size(), 5u);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].width, 64u);
    EXPECT_EQ(frames[i].height, 48u);
    EXPECT_EQ(frames[i].encoding, "mono16");
    EXPECT_EQ(frames[i].bytes_per_pixel, 2);
    EXPECT_GT(frames[i].camera_ns, 0);
    EXPECT_GT(frames[i].system_ns, 0);
    if (i > 0) {
      EXPECT_GT(frames[i].camera_ns, frames[i - 1].camera_ns);
      EXPECT_EQ(frames[i].frame_id % 65535, (frames[i - 1].frame_id + 1) % 65535);
    }
  }
  const StreamCounters n = cam.counters();
  EXPECT_EQ(n.completed, frames.size());
  EXPECT_EQ(n.incomplete, 0u);
  EXPECT_EQ(n.frame_id_gaps, 0u);
}

// A consumer slower than the camera empties the pool: the frames the camera had no buffer for
// are counted (Aravis's underruns), not silently lost. The Fake makes a frame every 40 ms; each
// callback here holds its buffer 150 ms, so with 2 buffers the camera finds none free again and
// again.
TEST_F(FakeInterface, CountsFramesLostToAnEmptyPool) {
  AravisCamera cam("Fake_1");
  CameraConfig c = fake_config();
  c.width = 64;
  c.height = 48;
  cam.configure(c);
  std::atomic<int> frames{0};
  cam.start(2, [&](const FrameView&) {
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
    ++frames;
  });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < deadline && (frames < 4 || cam.counters().underruns < 2))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const StreamCounters during = cam.counters();
  cam.stop();
  const StreamCounters after = cam.counters();  // kept after the stream is gone
  std::printf("slow consumer, 2 buffers: %llu frames delivered, %llu lost to underruns\n",
              static_cast<unsigned long long>(after.completed),
              static_cast<unsigned long long>(after.underruns));
  EXPECT_GE(frames.load(), 4);
  EXPECT_GE(during.underruns, 2u);
  EXPECT_GE(after.underruns, during.underruns);
  EXPECT_EQ(after.incomplete, 0u);
}

TEST_F(FakeInterface, ControlLostAtTheDeviceLayer) {
  AravisCamera cam("Fake_1");
  cam.configure(fake_config());
  EXPECT_FALSE(cam.lost());
  EXPECT_FALSE(cam.read_health().has_value());  // no DeviceTemperature; Width reads fine
  cam.inject_control_lost();
  EXPECT_TRUE(cam.lost());
  EXPECT_NE(cam.lost_reason().find("lost control"), std::string::npos);
}

TEST(CopyPixels, Mono12IsShiftedIntoMono16) {
  const std::uint16_t in[3] = {0, 1, 4095};
  FrameView f;
  f.data = reinterpret_cast<const std::uint8_t*>(in);
  f.width = 3;
  f.height = 1;
  f.bytes_per_pixel = 2;
  f.shift = 4;
  std::uint16_t out[3];
  copy_pixels(f, reinterpret_cast<std::uint8_t*>(out));
  EXPECT_EQ(out[0], 0);
  EXPECT_EQ(out[1], 16);
  EXPECT_EQ(out[2], 65520);
}
