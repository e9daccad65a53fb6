// erfinv_stage/AravisCameraNodelet: a GenICam camera (GigE Vision, USB3 Vision) through Aravis,
// hardware-triggered by the stage driver. The camera component does the work (open, configure,
// stream, reconnect, stamps); this nodelet translates to ROS.
//
//   publishes camera/image_raw + camera/camera_info   image_transport; camera_info_manager
//                                                     (~camera_info_url); mono8 or mono16
//             camera/status   diagnostic_msgs/DiagnosticStatus, latched, at every state change
//                             (the coordinator fails a capture during which the camera was lost)
//             /diagnostics    frame rate, dropped/incomplete buffers, missed triggers, stamp
//                             offset and its residual, temperature, connection state
//   subscribes stage_driver/exposure   erfinv_stage/ExposureEvent: the trigger the driver fired.
//                             Its frame is stamped with the exposure start; ~trigger_on_exposure
//                             (TriggerSource Software) sends a software trigger for it instead
//                             (rehearsal without the trigger line, and the Fake camera).
//   dynamic_reconfigure       exposure_time_us, gain (cfg/AravisCamera.cfg)
// Other frames carry the camera's timestamp on the host clock. Parameters:
// config/aravis_camera.yaml, checked at start-up; a value the camera refuses stops the nodelet
// with an error naming the feature, the value and what the camera allows. A camera that is not
// there (yet), or is lost, is retried every ~reconnect_period; diagnostics say ERROR meanwhile.
#include <camera_info_manager/camera_info_manager.h>
#include <diagnostic_msgs/DiagnosticStatus.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_reconfigure/server.h>
#include <erfinv_stage/AravisCameraConfig.h>
#include <erfinv_stage/ExposureEvent.h>
#include <image_transport/image_transport.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>

#include <atomic>
#include <memory>
#include <mutex>

#include "erfinv_stage/core/heap_retention.hpp"
#include "erfinv_stage/camera/camera_health.hpp"
#include "erfinv_stage/camera/camera_supervisor.hpp"
#include "erfinv_stage/camera/frame_stamper.hpp"
#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/ros/params.hpp"

namespace erfinv_stage {

namespace {
std::int64_t ns(const ros::Time& t) { return static_cast<std::int64_t>(t.toNSec()); }
ros::Time to_time(std::int64_t ns) { return ros::Time().fromNSec(static_cast<std::uint64_t>(ns)); }
}  // namespace

class AravisCameraNodelet : public nodelet::Nodelet {
 public:
  ~AravisCameraNodelet() override { supervisor_.reset(); }  // stream and control threads end first

 private:
  void onInit() override {
    retain_freed_heap_memory();  // process-wide: the manager's image buffers are reused
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    CameraSupervisor::Options opt;
    try {
      opt = load_options(pnh);
    } catch (const InvalidArgument& e) {
      NODELET_FATAL_STREAM("aravis camera cannot start: " << e.what());
      throw;
    }
    // Connect (a refused configuration throws) before advertising anything: a nodelet that
    // throws from onInit with live publishers crashes its loader when it is destroyed.
    stamper_ = std::make_unique<FrameStamper>(hold_ns_, offset_window_,
                                              [this](ReleasedFrame&& r) { publish(std::move(r)); });
    supervisor_ = std::make_unique<CameraSupervisor>(
        opt, [this](const FrameView& f) { on_frame(f); },
        [this](const CameraStatus& s) { on_status(s); });
    try {
      supervisor_->start();
    } catch (const InvalidArgument& e) {
      NODELET_FATAL_STREAM("aravis camera cannot start: " << e.what());
      supervisor_.reset();
      throw;
    }
    ros::NodeHandle camera_nh(nh, "camera");  // camera/set_camera_info, beside the image
    info_ = std::make_unique<camera_info_manager::CameraInfoManager>(
        camera_nh, params::get_string(pnh, "camera_name", "erfinv_camera"),
        pnh.param<std::string>("camera_info_url", ""));
    image_transport::ImageTransport it(nh);
    image_pub_ = it.advertiseCamera("camera/image_raw", 4);
    status_pub_ = nh.advertise<diagnostic_msgs::DiagnosticStatus>("camera/status", 1, true);
    advertised_ = true;
    publish_status(supervisor_->status());
    exposure_sub_ = nh.subscribe<ExposureEvent>("stage_driver/exposure", 10,
                                                [this](const ExposureEvent::ConstPtr& m) { on_exposure(*m); });
    reconfigure_ = std::make_unique<dynamic_reconfigure::Server<AravisCameraConfig>>(reconfigure_mutex_, pnh);
    reconfigure_->setCallback([this](AravisCameraConfig& c, uint32_t level) { on_reconfigure(c, level); });
    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    updater_->setHardwareID(opt.config.camera_id.empty() ? "first camera" : opt.config.camera_id);
    updater_->add("camera", this, &AravisCameraNodelet::diagnose);
    diag_timer_ = nh.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) { updater_->force_update(); });
    tick_timer_ = nh.createWallTimer(ros::WallDuration(0.02), [this](const ros::WallTimerEvent&) { tick(); });
  }

  CameraSupervisor::Options load_options(ros::NodeHandle& pnh) {
    CameraSupervisor::Options o;
    CameraConfig& c = o.config;
    if (params::get_bool(pnh, "enable_fake_interface", false)) enable_fake_interface();
    c.camera_id = pnh.param<std::string>("camera_id", "");
    c.pixel_format = params::get_one_of(pnh, "pixel_format", "Mono8", {"Mono8", "Mono12", "Mono16"});
    c.width = params::get_int_in_range(pnh, "width", 0, 0, 1 << 16);
    c.height = params::get_int_in_range(pnh, "height", 0, 0, 1 << 16);
    c.offset_x = params::get_int_in_range(pnh, "offset_x", 0, 0, 1 << 16);
    c.offset_y = params::get_int_in_range(pnh, "offset_y", 0, 0, 1 << 16);
    c.exposure_mode = pnh.param<std::string>("exposure_mode", "TriggerWidth");
    const double exposure = params::get_in_range(pnh, "exposure_time_us", 0.0, 0.0, 1e8);
    c.exposure_time_us = exposure > 0 ? exposure : NAN;
    const double gain = params::get_in_range(pnh, "gain", -1.0, -1.0, 1e4);
    c.gain = gain >= 0 ? gain : NAN;
    c.trigger_mode = params::get_one_of(pnh, "trigger_mode", "On", {"On", "Off"});
    c.trigger_source = params::get_string(pnh, "trigger_source", "Line0");
    c.trigger_activation = pnh.param<std::string>("trigger_activation", "RisingEdge");
    c.buffer_count = params::get_int_in_range(pnh, "buffer_count", 8, 2, 256);
    validate(c);
    o.reconnect_period_s = params::get_in_range(pnh, "reconnect_period", 1.0, 0.05, 60.0);
    o.health_period_s = params::get_in_range(pnh, "health_period", 1.0, 0.05, 60.0);
    frame_id_ = params::get_string(pnh, "frame_id", "camera");
    software_ = c.trigger_source == "Software";
    triggered_ = c.trigger_mode == "On";
    trigger_on_exposure_ = params::get_bool(pnh, "trigger_on_exposure", false);
    if (trigger_on_exposure_ && !(software_ && triggered_))
      throw InvalidArgument(pnh.resolveName("trigger_on_exposure"), "true",
                            "needs trigger_mode On and trigger_source Software");
    latency_max_ = params::get_in_range(pnh, "frame_latency_max", 1.0, 0.001, 60.0);
    // A hardware-triggered frame waits for the driver's event (it comes after the move).
    const double wait = params::get_in_range(pnh, "event_wait", 5.0, 0.0, 600.0);
    hold_ns_ = triggered_ && !software_ ? static_cast<std::int64_t>(wait * 1e9) : 0;
    offset_window_ = static_cast<std::size_t>(params::get_int_in_range(pnh, "offset_window", 64, 2, 100000));
    return o;
  }

  // Stream thread: one copy into the message; the stamper decides its stamp and when it goes.
  void on_frame(const FrameView& f) {
    auto img = boost::make_shared<sensor_msgs::Image>();
    img->header.frame_id = frame_id_;
    img->width = f.width;
    img->height = f.height;
    img->encoding = f.encoding;
    img->step = f.width * static_cast<std::uint32_t>(f.bytes_per_pixel);
    img->data.resize(static_cast<std::size_t>(img->step) * f.height);
    copy_pixels(f, img->data.data());
    const std::int64_t now = ns(ros::Time::now());
    stamper_->add_frame(f.frame_id, f.camera_ns, f.system_ns > 0 ? f.system_ns : now,
                        sensor_msgs::ImageConstPtr(img), now);
  }

  // Under the stamper's lock: frames leave in order.
  void publish(ReleasedFrame&& r) {
    if (!advertised_) return;  // the first frames of the start-up, before onInit is done
    auto img = boost::const_pointer_cast<sensor_msgs::Image>(
        std::any_cast<sensor_msgs::ImageConstPtr>(r.frame.payload));
    img->header.stamp = to_time(r.stamp_ns);
    auto info = boost::make_shared<sensor_msgs::CameraInfo>(info_->getCameraInfo());
    info->header = img->header;
    if (info->width == 0) info->width = img->width, info->height = img->height;  // uncalibrated
    image_pub_.publish(img, info);
    ++published_;
    if (r.matched) NODELET_DEBUG_STREAM("frame " << r.frame.frame_id << " is the exposure of " << r.trajectory_id);
  }

  void on_exposure(const ExposureEvent& ev) {
    if (!triggered_ || (software_ && !trigger_on_exposure_)) return;  // not our trigger
    AnnouncedTrigger t;
    t.trajectory_id = ev.trajectory_id;
    t.stamp_ns = ns(ev.start);
    const std::int64_t latency = static_cast<std::int64_t>(latency_max_ * 1e9);
    const std::int64_t now = ns(ros::Time::now());
    if (software_) {  // announced before it is sent: its frame comes after now
      t.earliest_ns = now;
      t.latest_ns = now + (ns(ev.end) - ns(ev.start)) + latency;
    } else {  // the driver fired it already: the frame came (or comes) after the edge
      t.earliest_ns = ns(ev.start);
      t.latest_ns = ns(ev.end) + latency;
    }
    stamper_->announce(t, now);
    if (software_) supervisor_->software_trigger();
  }

  void tick() {
    stamper_->tick(ns(ros::Time::now()));
    for (const AnnouncedTrigger& t : stamper_->take_missed())
      NODELET_WARN_STREAM("no frame for the trigger of '" << t.trajectory_id << "' (exposure start "
                          << to_time(t.stamp_ns) << "): the camera dropped it or never saw the trigger");
  }

  void on_status(const CameraStatus& s) {
    if (s.state == CameraState::kLost) stamper_->camera_lost();
    if (advertised_) publish_status(s);
  }

  void publish_status(const CameraStatus& s) {
    diagnostic_msgs::DiagnosticStatus msg;
    msg.name = getName();
    msg.hardware_id = s.camera.id;
    msg.level = s.state == CameraState::kStreaming ? msg.OK : msg.ERROR;
    msg.message = std::string(to_string(s.state)) + ": " + s.reason;
    status_pub_.publish(msg);
    if (s.state == CameraState::kStreaming)
      NODELET_INFO_STREAM("camera " << s.camera.id << " (" << s.camera.vendor << " " << s.camera.model
                          << ", " << s.camera.protocol << ") " << s.reason << ": " << s.settings.pixel_format
                          << " " << s.settings.width << " x " << s.settings.height << ", trigger "
                          << s.settings.trigger_mode << " " << s.settings.trigger_source);
    if (s.state == CameraState::kStreaming && info_ && info_->isCalibrated()) {
      const sensor_msgs::CameraInfo ci = info_->getCameraInfo();
      if (ci.width != static_cast<std::uint32_t>(s.settings.width) ||
          ci.height != static_cast<std::uint32_t>(s.settings.height))
        NODELET_WARN_STREAM("the calibration (camera_info_url) is for " << ci.width << " x " << ci.height
                            << ", the camera streams " << s.settings.width << " x " << s.settings.height
                            << ": camera_info does not fit the images");
    }
    if (s.state != CameraState::kStreaming)
      NODELET_ERROR_STREAM("camera " << to_string(s.state) << ": " << s.reason);
  }

  void on_reconfigure(AravisCameraConfig& c, uint32_t) {
    const CameraStatus s = supervisor_->status();
    if (first_reconfigure_) {  // the start-up values were set at connection; show what took
      first_reconfigure_ = false;
      if (std::isfinite(s.settings.exposure_time_us)) c.exposure_time_us = s.settings.exposure_time_us;
      if (std::isfinite(s.settings.gain_value)) c.gain = s.settings.gain_value;
      return;
    }
    try {
      if (c.exposure_time_us > 0 && c.exposure_time_us != s.settings.exposure_time_us) {
        check_number(s.settings.exposure, c.exposure_time_us);
        supervisor_->set_exposure_time_us(c.exposure_time_us);
      }
      if (c.gain >= 0 && c.gain != s.settings.gain_value) {
        check_number(s.settings.gain, c.gain);
        supervisor_->set_gain(c.gain);
      }
    } catch (const InvalidArgument& e) {
      NODELET_WARN_STREAM("reconfigure refused: " << e.what());
      c.exposure_time_us = s.settings.exposure_time_us;
      c.gain = s.settings.gain_value;
    }
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& st) {
    const CameraStatus s = supervisor_->status();
    const StamperStats sp = stamper_->stats();
    const ros::WallTime now = ros::WallTime::now();
    const std::uint64_t published = published_;
    const double dt = last_diag_.isZero() ? 0.0 : (now - last_diag_).toSec();
    const double rate = dt > 0 ? static_cast<double>(published - last_published_) / dt : 0.0;
    const CameraHealth h = assess_camera(s, sp, rate, have_prev_ ? &prev_ : nullptr,
                                         have_prev_ ? &prev_stamps_ : nullptr);
    for (const auto& kv : h.values) st.add(kv.first, kv.second);
    st.summary(static_cast<unsigned char>(h.level), h.summary);
    last_diag_ = now;
    last_published_ = published;
    prev_ = s;
    prev_stamps_ = sp;
    have_prev_ = true;
  }

  std::string frame_id_ = "camera";
  bool software_ = false, triggered_ = true, trigger_on_exposure_ = false, first_reconfigure_ = true;
  double latency_max_ = 1.0;
  std::int64_t hold_ns_ = 0;
  std::size_t offset_window_ = 64;
  std::atomic<std::uint64_t> published_{0};
  std::atomic<bool> advertised_{false};
  std::uint64_t last_published_ = 0;
  ros::WallTime last_diag_;
  CameraStatus prev_;
  StamperStats prev_stamps_;
  bool have_prev_ = false;

  std::unique_ptr<camera_info_manager::CameraInfoManager> info_;
  image_transport::CameraPublisher image_pub_;
  ros::Publisher status_pub_;
  ros::Subscriber exposure_sub_;
  std::unique_ptr<FrameStamper> stamper_;
  boost::recursive_mutex reconfigure_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<AravisCameraConfig>> reconfigure_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::WallTimer diag_timer_, tick_timer_;
  std::unique_ptr<CameraSupervisor> supervisor_;  // last: its threads stop first
};

}  // namespace erfinv_stage

PLUGINLIB_EXPORT_CLASS(erfinv_stage::AravisCameraNodelet, nodelet::Nodelet)
