// rostest: the Aravis camera nodelet on Aravis's fake cameras (test/aravis_camera.test).
//   1. GigE fake, software trigger on announced exposures: exactly N images for N triggers, the
//      configured size and encoding, in order, each stamped with its exposure start (monotonic);
//   2. GigE fake: one trigger after seconds of nothing yields its frame, and nothing is counted
//      missing (aravis#818: sparse triggers whose first frame is dropped);
//   3. a feature value the camera refuses (PixelFormat Mono12 on the Fake) stops the node at
//      start-up with an error naming the feature, the value and what the camera allows;
//   4. a capture through the coordinator with the mock stage and the in-library Fake camera ends
//      with a CaptureReport: deblurred, MSE/PSNR NaN (no latent view) and the report says so;
//   5. GigE fake killed during a capture: the capture fails with that reason, diagnostics go to
//      ERROR, the announced trigger counts as missed, the manager (and the other camera) live
//      on; the camera is back when the fake returns, and triggers work again.
#include <actionlib/client/simple_action_client.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <dynamic_reconfigure/Reconfigure.h>
#include <erfinv_stage/CaptureAction.h>
#include <erfinv_stage/ExposureEvent.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <nodelet/NodeletUnload.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "capture_goal.hpp"

extern char** environ;

using namespace erfinv_stage;
using Client = actionlib::SimpleActionClient<CaptureAction>;

namespace {

bool wait_for(const std::function<bool()>& pred, double timeout_s) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout_s);
  while (ros::ok() && ros::WallTime::now() < end) {
    if (pred()) return true;
    ros::WallDuration(0.02).sleep();
  }
  return pred();
}

// The GigE Vision fake camera as a process of its own on 127.0.0.1 (GVCP port 3956).
class GvFake {
 public:
  ~GvFake() { kill(); }
  bool start() {
    // Another run's fake (or anything on 3956) would answer instead: wait for the port.
    if (!wait_for([] { return port_free(); }, 10.0)) return false;
    const char* argv[] = {"arv-fake-gv-camera-0.8", "-i", "127.0.0.1", "-s", "ERFINV01", nullptr};
    if (posix_spawnp(&pid_, argv[0], nullptr, nullptr, const_cast<char**>(argv), environ) != 0) {
      pid_ = -1;
      return false;
    }
    return wait_for([] { return !port_free(); }, 5.0);
  }
  void kill() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }

 private:
  static bool port_free() {
    const int s = socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(3956);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    const bool ok = bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    close(s);
    return ok;
  }
  pid_t pid_ = -1;
};

struct Seen {
  std::mutex m;
  std::map<std::string, std::vector<sensor_msgs::Image>> images;
  std::map<std::string, std::vector<sensor_msgs::CameraInfo>> infos;
  std::map<std::string, diagnostic_msgs::DiagnosticStatus> diag;  // newest per name
  std::map<std::string, int> worst_level;                          // since the last reset
  std::vector<sensor_msgs::Image> restored;
};
Seen seen;

std::size_t count(const std::string& topic) {
  std::lock_guard<std::mutex> lock(seen.m);
  return seen.images[topic].size();
}

std::string diag_value(const std::string& name, const std::string& key) {
  std::lock_guard<std::mutex> lock(seen.m);
  for (const auto& kv : seen.diag[name].values)
    if (kv.key == key) return kv.value;
  return "";
}

int diag_level(const std::string& name) {
  std::lock_guard<std::mutex> lock(seen.m);
  return seen.diag.count(name) ? seen.diag[name].level : -1;
}

constexpr const char* kFakeDiag = "aravis_camera: camera";  // diagnostic_updater drops the leading /
constexpr const char* kGigeDiag = "gige/aravis_camera: camera";

ExposureEvent event(const std::string& id) {
  ExposureEvent ev;
  ev.trajectory_id = id;
  ev.start = ros::Time::now();
  ev.end = ev.start + ros::Duration(0.001);
  ev.mid = ev.start + ros::Duration(0.0005);
  ev.header.stamp = ev.start;
  return ev;
}

void on_diagnostics(const diagnostic_msgs::DiagnosticArrayConstPtr& m) {
  std::lock_guard<std::mutex> lock(seen.m);
  for (const auto& s : m->status) {
    seen.diag[s.name] = s;
    seen.worst_level[s.name] = std::max(seen.worst_level[s.name], static_cast<int>(s.level));
  }
}

void on_restored(const sensor_msgs::ImageConstPtr& m) {
  std::lock_guard<std::mutex> lock(seen.m);
  seen.restored.push_back(*m);
}

class AravisCameraNodeTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    nh_ = new ros::NodeHandle;
    for (const std::string t : {"/camera/image_raw", "/gige/camera/image_raw"}) {
      subs_.push_back(nh_->subscribe<sensor_msgs::Image>(t, 50, [t](const sensor_msgs::ImageConstPtr& m) {
        std::lock_guard<std::mutex> lock(seen.m);
        seen.images[t].push_back(*m);

      }));
    }
    for (const std::string t : {"/camera/camera_info", "/gige/camera/camera_info"}) {
      subs_.push_back(nh_->subscribe<sensor_msgs::CameraInfo>(t, 50, [t](const sensor_msgs::CameraInfoConstPtr& m) {
        std::lock_guard<std::mutex> lock(seen.m);
        seen.infos[t].push_back(*m);
      }));
    }
    subs_.push_back(nh_->subscribe("/diagnostics", 50, &on_diagnostics));
    subs_.push_back(nh_->subscribe("/coordinator/restored", 2, &on_restored));
    gige_events_ = nh_->advertise<ExposureEvent>("/gige/stage_driver/exposure", 10);
    fake_ = new GvFake;
    // A failure here would only skip the tests (gtest): SetUp() fails each one with it instead.
    if (!fake_->start()) {
      setup_error_ = "arv-fake-gv-camera-0.8 did not start on 127.0.0.1:3956";
    } else if (!wait_for([] { return diag_level(kGigeDiag) == 0 && count("/camera/image_raw") > 0; }, 40.0)) {
      setup_error_ = "cameras not streaming: GigE: " + diag_value(kGigeDiag, "reason") + "; Fake: " +
                     std::to_string(count("/camera/image_raw")) + " frames, " + diag_value(kFakeDiag, "reason");
    } else if (!wait_for([] { return gige_events_.getNumSubscribers() > 0; }, 10.0)) {
      setup_error_ = "nobody subscribes /gige/stage_driver/exposure";
    } else if (!wait_for([] {
                 for (const auto& s : subs_)
                   if (s.getNumPublishers() == 0 && s.getTopic() != "/coordinator/restored") return false;
                 return true;
               }, 10.0)) {
      // The GigE nodelet advertises late (its first connection attempt, before the fake ran).
      setup_error_ = "not connected to every camera topic";
    }
  }
  void SetUp() override { ASSERT_TRUE(setup_error_.empty()) << setup_error_; }
  static void TearDownTestSuite() {
    // The GigE camera goes first: closing a camera that no longer answers takes Aravis seconds.
    nodelet::NodeletUnload unload;
    unload.request.name = "/gige/aravis_camera";
    ros::service::call("/erfinv_manager/unload_nodelet", unload);
    delete fake_;
    gige_events_.shutdown();
    subs_.clear();
    delete nh_;
  }

  static ros::NodeHandle* nh_;
  static std::vector<ros::Subscriber> subs_;
  static ros::Publisher gige_events_;
  static GvFake* fake_;
  static std::string setup_error_;
};
std::string AravisCameraNodeTest::setup_error_;
ros::NodeHandle* AravisCameraNodeTest::nh_ = nullptr;
std::vector<ros::Subscriber> AravisCameraNodeTest::subs_;
ros::Publisher AravisCameraNodeTest::gige_events_;
GvFake* AravisCameraNodeTest::fake_ = nullptr;

}  // namespace

TEST_F(AravisCameraNodeTest, GigeSoftwareTriggersYieldExactlyNFrames) {
  const std::string topic = "/gige/camera/image_raw", info = "/gige/camera/camera_info";
  {
    std::lock_guard<std::mutex> lock(seen.m);
    seen.images[topic].clear();
    seen.infos[info].clear();
  }
  constexpr int kN = 5;
  std::vector<ExposureEvent> sent;
  for (int i = 0; i < kN; ++i) {
    sent.push_back(event("n" + std::to_string(i)));
    gige_events_.publish(sent.back());

    ros::WallDuration(0.2).sleep();
  }
  EXPECT_TRUE(wait_for([&] { return count(topic) >= kN; }, 5.0)) << count(topic) << " images";
  ros::WallDuration(0.5).sleep();  // nothing more may come
  std::lock_guard<std::mutex> lock(seen.m);
  const auto& imgs = seen.images[topic];
  for (const auto& img : imgs) {
    std::string which = "unannounced";
    for (const auto& ev : sent)
      if (ev.start == img.header.stamp) which = ev.trajectory_id;
    ROS_INFO("image stamped %.6f (%s)", img.header.stamp.toSec(), which.c_str());
  }
  ASSERT_EQ(imgs.size(), static_cast<std::size_t>(kN));
  for (int i = 0; i < kN; ++i) {
    EXPECT_EQ(imgs[i].width, 128u);
    EXPECT_EQ(imgs[i].height, 96u);
    EXPECT_EQ(imgs[i].encoding, "mono8");
    EXPECT_EQ(imgs[i].step, 128u);
    EXPECT_EQ(imgs[i].data.size(), 128u * 96u);
    EXPECT_EQ(imgs[i].header.frame_id, "camera");
    EXPECT_EQ(imgs[i].header.stamp, sent[i].start) << "image " << i << " is not its trigger's exposure";
    if (i > 0) {
      EXPECT_GT(imgs[i].header.stamp, imgs[i - 1].header.stamp);
    }
  }
  ASSERT_EQ(seen.infos[info].size(), static_cast<std::size_t>(kN));
  EXPECT_EQ(seen.infos[info].back().header.stamp, imgs.back().header.stamp);
  EXPECT_EQ(seen.infos[info].back().width, 128u);
}

// camera_info_manager: the Fake's camera_info is the calibration at ~camera_info_url, stamped
// like its image; the GigE camera has none (uncalibrated: the size only, K all zero).
TEST_F(AravisCameraNodeTest, CameraInfoFromTheCalibrationUrl) {
  ASSERT_TRUE(wait_for([] {
    std::lock_guard<std::mutex> lock(seen.m);
    return !seen.infos["/camera/camera_info"].empty() && !seen.infos["/gige/camera/camera_info"].empty();
  }, 5.0));
  std::lock_guard<std::mutex> lock(seen.m);
  const sensor_msgs::CameraInfo& info = seen.infos["/camera/camera_info"].back();
  EXPECT_EQ(info.width, 320u);
  EXPECT_EQ(info.height, 240u);
  EXPECT_EQ(info.K[0], 400.0);
  EXPECT_EQ(info.K[2], 160.5);
  EXPECT_EQ(info.K[4], 401.0);
  EXPECT_EQ(info.distortion_model, "plumb_bob");
  ASSERT_EQ(info.D.size(), 5u);
  EXPECT_EQ(info.D[0], -0.1);
  EXPECT_EQ(info.header.frame_id, "camera");
  // (The newest info's image may still be on its way: any earlier pair will do.)
  std::set<ros::Time> image_stamps;
  for (const auto& img : seen.images["/camera/image_raw"]) image_stamps.insert(img.header.stamp);
  std::size_t paired = 0;
  for (const auto& i : seen.infos["/camera/camera_info"]) paired += image_stamps.count(i.header.stamp);
  EXPECT_GE(paired + 1, seen.infos["/camera/camera_info"].size()) << "camera_info not stamped like its image";
  const sensor_msgs::CameraInfo& gige = seen.infos["/gige/camera/camera_info"].back();
  EXPECT_EQ(gige.width, 128u);
  EXPECT_EQ(gige.K[0], 0.0);
}

TEST_F(AravisCameraNodeTest, OneTriggerAfterALongIdleYieldsItsFrame) {
  const std::string topic = "/gige/camera/image_raw";
  const std::string missed_before = diag_value(kGigeDiag, "triggers_missed");
  const std::size_t before = count(topic);
  ros::WallDuration(4.0).sleep();  // seconds of nothing
  EXPECT_EQ(count(topic), before) << "frames without a trigger";
  const ExposureEvent ev = event("after-idle");
  gige_events_.publish(ev);
  ASSERT_TRUE(wait_for([&] { return count(topic) == before + 1; }, 3.0)) << "the frame after the idle is missing";
  {
    std::lock_guard<std::mutex> lock(seen.m);
    EXPECT_EQ(seen.images[topic].back().header.stamp, ev.start);
  }
  ros::WallDuration(1.5).sleep();  // a diagnostics round
  EXPECT_EQ(count(topic), before + 1);
  EXPECT_EQ(diag_value(kGigeDiag, "triggers_missed"), missed_before);
  EXPECT_EQ(diag_value(kGigeDiag, "triggers_missed"), "0");
  EXPECT_EQ(diag_value(kGigeDiag, "buffers_incomplete"), "0") << diag_value(kGigeDiag, "buffers_incomplete_last");
  EXPECT_EQ(diag_value(kGigeDiag, "stream_receiver"), "udp socket");
  ROS_INFO("GigE fake: buffers returned unused %s", diag_value(kGigeDiag, "buffers_returned_unused").c_str());
  ROS_INFO("GigE fake: stamp offset %s s, residual RMS %s us (max %s us), frames %s",
           diag_value(kGigeDiag, "stamp_offset_s").c_str(),
           diag_value(kGigeDiag, "stamp_offset_residual_rms_us").c_str(),
           diag_value(kGigeDiag, "stamp_offset_residual_max_us").c_str(),
           diag_value(kGigeDiag, "frames_published").c_str());
}

// dynamic_reconfigure: a value the camera takes is set (and read back in the diagnostics); one
// it refuses leaves the old one, and the reply says so.
TEST_F(AravisCameraNodeTest, ReconfigureExposure) {
  auto set_exposure = [](double us) -> double {
    dynamic_reconfigure::Reconfigure srv;
    dynamic_reconfigure::DoubleParameter p;
    p.name = "exposure_time_us";
    p.value = us;
    srv.request.config.doubles.push_back(p);
    EXPECT_TRUE(ros::service::call("/gige/aravis_camera/set_parameters", srv));
    for (const auto& d : srv.response.config.doubles)
      if (d.name == "exposure_time_us") return d.value;
    return NAN;
  };
  EXPECT_EQ(set_exposure(2500.0), 2500.0);
  EXPECT_TRUE(wait_for([] { return diag_value(kGigeDiag, "ExposureTimeAbs") == "2500"; }, 5.0))
      << diag_value(kGigeDiag, "ExposureTimeAbs");
  EXPECT_EQ(set_exposure(5.0), 2500.0);  // below the Fake's 10 us
  ros::WallDuration(1.2).sleep();
  EXPECT_EQ(diag_value(kGigeDiag, "ExposureTimeAbs"), "2500");
  EXPECT_EQ(diag_level(kGigeDiag), 0);
}

TEST_F(AravisCameraNodeTest, RefusedFeatureValueIsAStartUpError) {
  ros::param::set("/refused_camera/enable_fake_interface", true);
  ros::param::set("/refused_camera/camera_id", std::string("Fake_1"));
  ros::param::set("/refused_camera/exposure_mode", std::string(""));
  ros::param::set("/refused_camera/pixel_format", std::string("Mono12"));  // the Fake has no Mono12
  std::array<char, 4096> exe{};
  const ssize_t n = readlink("/proc/self/exe", exe.data(), exe.size() - 1);
  ASSERT_GT(n, 0);
  std::string dir(exe.data(), static_cast<std::size_t>(n));
  dir = dir.substr(0, dir.find_last_of('/'));
  const std::string cmd = dir + "/aravis_camera_node __name:=refused_camera 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  std::array<char, 512> buf{};
  while (fgets(buf.data(), static_cast<int>(buf.size()), p)) out += buf.data();
  const int status = pclose(p);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << "status " << status << ":\n" << out;
  EXPECT_NE(out.find("camera feature PixelFormat = 'Mono12' is invalid: the camera allows one of"),
            std::string::npos) << out;
  EXPECT_NE(out.find("Mono8"), std::string::npos) << out;
  EXPECT_NE(out.find("Mono16"), std::string::npos) << out;
}

TEST_F(AravisCameraNodeTest, CaptureWithTheFakeCameraEndsWithAReport) {
  Client client("/coordinator/capture", true);
  ASSERT_TRUE(client.waitForServer(ros::Duration(30)));
  client.sendGoal(capture_goal("erfinv", false));
  ASSERT_TRUE(client.waitForResult(ros::Duration(60)));
  const CaptureReport r = client.getResult()->report;
  ASSERT_TRUE(r.success) << r.message;
  ROS_INFO_STREAM("CaptureReport with the Fake camera:\n" << r);
  EXPECT_NE(r.message.find("no latent view (a real camera): MSE and PSNR are NaN"), std::string::npos) << r.message;
  EXPECT_TRUE(std::isnan(r.mse_blurred));
  EXPECT_TRUE(std::isnan(r.mse_restored_expected));
  EXPECT_TRUE(std::isnan(r.mse_restored_refined));
  EXPECT_TRUE(std::isnan(r.psnr_blurred));
  EXPECT_TRUE(std::isnan(r.psnr_restored_expected));
  EXPECT_GT(r.exposure.end, r.exposure.start);
  ASSERT_TRUE(wait_for([] {
    std::lock_guard<std::mutex> lock(seen.m);
    return !seen.restored.empty();
  }, 5.0));
  ros::WallDuration(1.5).sleep();  // a diagnostics round after the capture
  ROS_INFO("Fake camera: stamp offset %s s, residual RMS %s us (max %s us), camera stamp - exposure start %s us, "
           "triggers matched %s, missed %s",
           diag_value(kFakeDiag, "stamp_offset_s").c_str(),
           diag_value(kFakeDiag, "stamp_offset_residual_rms_us").c_str(),
           diag_value(kFakeDiag, "stamp_offset_residual_max_us").c_str(),
           diag_value(kFakeDiag, "camera_stamp_minus_exposure_start_us").c_str(),
           diag_value(kFakeDiag, "triggers_matched").c_str(), diag_value(kFakeDiag, "triggers_missed").c_str());
  EXPECT_EQ(diag_value(kFakeDiag, "triggers_missed"), "0");
  EXPECT_NE(diag_value(kFakeDiag, "triggers_matched"), "0");
  std::lock_guard<std::mutex> lock(seen.m);
  // The deblur ran on the Fake camera's frame: the one stamped with the exposure start.
  const sensor_msgs::Image& restored = seen.restored.back();
  EXPECT_EQ(restored.header.stamp, r.exposure.start);
  EXPECT_EQ(restored.width, 320u);
  EXPECT_EQ(restored.height, 240u);
  EXPECT_EQ(restored.encoding, "32FC1");
  int frames_at_start = 0;
  for (const auto& img : seen.images["/camera/image_raw"]) frames_at_start += img.header.stamp == r.exposure.start;
  EXPECT_EQ(frames_at_start, 1);
}

TEST_F(AravisCameraNodeTest, CameraLostDuringACaptureFailsItAndRecovers) {
  Client client("/gige/coordinator/capture", true);
  ASSERT_TRUE(client.waitForServer(ros::Duration(30)));
  std::mutex m;
  bool moving = false;
  client.sendGoal(capture_goal("erfinv", false), Client::SimpleDoneCallback(), Client::SimpleActiveCallback(),
                  [&](const CaptureFeedbackConstPtr& fb) {
                    std::lock_guard<std::mutex> lock(m);
                    moving = moving || fb->phase == "moving";
                  });
  ASSERT_TRUE(wait_for([&] {
    std::lock_guard<std::mutex> lock(m);
    return moving;
  }, 30.0));
  {
    std::lock_guard<std::mutex> lock(seen.m);
    seen.worst_level[kGigeDiag] = 0;
  }
  fake_->kill();  // the camera is unplugged mid-capture
  const ros::WallTime killed = ros::WallTime::now();
  ASSERT_TRUE(client.waitForResult(ros::Duration(40)));
  const CaptureReport r = client.getResult()->report;
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.message.find("the camera was lost during the capture"), std::string::npos) << r.message;
  ROS_INFO("capture failed %.2f s after the kill: %s", (ros::WallTime::now() - killed).toSec(), r.message.c_str());
  ASSERT_TRUE(wait_for([] {
    std::lock_guard<std::mutex> lock(seen.m);
    return seen.worst_level[kGigeDiag] == 2;
  }, 10.0)) << "no ERROR diagnostics";
  ROS_INFO("diagnostics while lost: %s", diag_value(kGigeDiag, "reason").c_str());
  EXPECT_GE(std::stoi(diag_value(kGigeDiag, "triggers_missed")), 1) << "the capture's trigger was not counted";
  // The manager and the other camera live on.
  std::vector<std::string> nodes;
  ASSERT_TRUE(ros::master::getNodes(nodes));
  EXPECT_NE(std::find(nodes.begin(), nodes.end(), "/erfinv_manager"), nodes.end());
  const std::size_t fake_frames = count("/camera/image_raw");
  EXPECT_TRUE(wait_for([&] { return count("/camera/image_raw") > fake_frames + 5; }, 3.0));

  // The camera comes back.
  ASSERT_TRUE(fake_->start());
  const ros::WallTime back = ros::WallTime::now();
  ASSERT_TRUE(wait_for([] { return diag_level(kGigeDiag) == 0 && diag_value(kGigeDiag, "state") == "streaming"; }, 40.0))
      << diag_value(kGigeDiag, "reason");
  ROS_INFO("GigE camera streaming again %.2f s after the fake returned (connects %s, losses %s)",
           (ros::WallTime::now() - back).toSec(), diag_value(kGigeDiag, "connects").c_str(),
           diag_value(kGigeDiag, "losses").c_str());
  EXPECT_EQ(diag_value(kGigeDiag, "losses"), "1");
  const std::size_t before = count("/gige/camera/image_raw");
  const ExposureEvent ev = event("after-recovery");
  gige_events_.publish(ev);
  ASSERT_TRUE(wait_for([&] { return count("/gige/camera/image_raw") == before + 1; }, 5.0));
  std::lock_guard<std::mutex> lock(seen.m);
  EXPECT_EQ(seen.images["/gige/camera/image_raw"].back().header.stamp, ev.start);
}
