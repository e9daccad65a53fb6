// erfinv_stage/MockCameraNodelet: what a camera on the carriage would record, rendered from the
// stage driver's executed (mock: ground-truth) motion and exposure events, so that the whole
// system runs with no hardware. A real camera driver publishes the same topics.
//
// Inputs (public handle, relative names, remappable):
//   stage_driver/exposure   erfinv_stage/ExposureEvent (trigger: start, end, trajectory id)
//   stage_driver/executed   erfinv_stage/StageTrajectory (dense samples, header.stamp = ROS time
//                           of t = 0 of the samples)
// When both have arrived for the same trajectory id, a worker thread (never the callback thread)
// renders the capture and publishes, in this order (public handle, image_transport names):
//   stream/image_raw + stream/camera_info  short frames (~stream_mode, imaging/stream_mode.hpp):
//                        second_camera: at ~stream_rate during the move (the exposure window +-
//                        ~stream_margin, or the whole move), ~stream_exposure long, stamped at
//                        their centre, ~stream_width x ~stream_height centred on the ROI;
//                        pulse_train: one per frame pulse of the event, stamped at
//                        the pulse centre; none: no stream;
//   camera/image_raw + camera/camera_info  the long exposure over [start, end] with the noise model,
//                        quantized to ~bit_depth, stamped at the exposure start, frame ~frame_id;
//   camera/latent        the sharp view (32FC1, noiseless, unquantized) at the exposure centre
//                        x_eps (from the executed message's spec; the position at the exposure's
//                        mid time when x_eps is not inside the window's motion), same stamp;
//   camera/exposure      the ExposureEvent echoed (trajectory id, same stamp). Published last: it
//                        says that the capture's images are all out.
// Stream subscribers must queue a whole capture's frames (they come in a burst after the move):
// ~stream_rate * span frames, e.g. 120 for the default window.
// Image formation (imaging/capture_renderer.hpp, exposure_renderer.hpp): B = K (x) L with K the PSF of the executed
// motion at px_per_mm = focal_length_px / working_distance_mm and ~motion_angle_deg (default
// 180: a camera moving +x sees the scene move to -columns; the deblur must use the same angle).
// A capture whose exposure would leave the scene is refused with an error saying by how much (a
// stream span that leaves it: no stream, the exposure is still published). Parameters:
// config/mock_camera.yaml (the README's nodelet table), checked at start-up (a bad value stops
// the nodelet naming it).
#include "erfinv_stage/ros/conversions.hpp"

#include <diagnostic_updater/diagnostic_updater.h>
#include <image_transport/image_transport.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/image_encodings.h>

#include <chrono>
#include <mutex>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/imaging/capture_renderer.hpp"
#include "erfinv_stage/imaging/scene.hpp"
#include "erfinv_stage/ros/guarded.hpp"
#include "erfinv_stage/imaging/stream_mode.hpp"
#include "erfinv_stage/ros/mock_capture_inputs.hpp"
#include "erfinv_stage/ros/image_conversions.hpp"
#include "erfinv_stage/ros/pair_by_key.hpp"
#include "erfinv_stage/ros/params.hpp"
#include "erfinv_stage/ros/ros_time.hpp"
#include "erfinv_stage/ros/work_queue.hpp"

namespace erfinv_stage {

class MockCameraNodelet : public nodelet::Nodelet {
 public:
  ~MockCameraNodelet() override { jobs_.stop(); }

 private:
  struct Job {
    ExposureEvent exposure;
    StageTrajectory executed;
  };

  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    try {
      load_parameters(pnh);
    } catch (const std::exception& e) {
      NODELET_FATAL_STREAM("mock camera cannot start: " << e.what());
      throw;
    }
    it_ = std::make_unique<image_transport::ImageTransport>(nh);
    const int stream_queue = params::get_int_in_range(pnh, "stream_queue_size", 2000, 1, 1000000);
    camera_pub_ = it_->advertiseCamera("camera/image_raw", 4);
    stream_pub_ = it_->advertiseCamera("stream/image_raw", stream_queue);
    latent_pub_ = it_->advertise("camera/latent", 4);
    exposure_pub_ = nh.advertise<ExposureEvent>("camera/exposure", 16);

    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    updater_->setHardwareID("mock_camera");
    updater_->add("mock camera", this, &MockCameraNodelet::diagnose);
    diag_timer_ = nh.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) { updater_->update(); });

    jobs_.start({}, [this](Job& job) { render_and_publish(job); });
    exposure_sub_ = nh.subscribe<ExposureEvent>("stage_driver/exposure", 16, guarded_callback<ExposureEvent>(
        "mock camera: stage_driver/exposure", [this](const auto& m) { on_exposure(m); }));
    executed_sub_ = nh.subscribe<StageTrajectory>("stage_driver/executed", 4, guarded_callback<StageTrajectory>(
        "mock camera: stage_driver/executed", [this](const auto& m) { on_executed(m); }));
    const cv::Rect roi = settings_.camera.effective_roi();
    NODELET_INFO_STREAM("mock camera ready: " << roi.width << "x" << roi.height << " "
                        << encoding_ << " (" << settings_.camera.bit_depth << " bit), "
                        << settings_.camera.px_per_mm() << " px/mm, motion "
                        << settings_.camera.motion_angle_deg << " deg, scene " << scene_.cols << "x"
                        << scene_.rows << ", stream " << to_string(stream_mode_));
  }

  void load_parameters(const ros::NodeHandle& pnh) {
    CaptureRenderSettings s;
    CameraModel& cam = s.camera;
    cam.focal_length_px = params::get_positive(pnh, "focal_length_px", cam.focal_length_px);
    cam.working_distance_mm = params::get_positive(pnh, "working_distance_mm", cam.working_distance_mm);
    cam.sensor_width = params::get_int_in_range(pnh, "sensor_width", cam.sensor_width, 1, 100000);
    cam.sensor_height = params::get_int_in_range(pnh, "sensor_height", cam.sensor_height, 1, 100000);
    cam.roi.x = params::get_int_in_range(pnh, "roi_x", 0, 0, cam.sensor_width - 1);
    cam.roi.y = params::get_int_in_range(pnh, "roi_y", 0, 0, cam.sensor_height - 1);
    cam.roi.width = params::get_int_in_range(pnh, "roi_width", 0, 0, cam.sensor_width - cam.roi.x);
    cam.roi.height = params::get_int_in_range(pnh, "roi_height", 0, 0, cam.sensor_height - cam.roi.y);
    if (cam.roi.width == 0 || cam.roi.height == 0) {
      if (cam.roi.x != 0 || cam.roi.y != 0 || cam.roi.width != cam.roi.height)
        throw InvalidArgument(pnh.resolveName("roi_width"), std::to_string(cam.roi.width),
                               "roi_width and roi_height must both be > 0, or all roi_* 0 (full sensor)");
      cam.roi = cv::Rect();
    }
    cam.motion_angle_deg = params::get_in_range(pnh, "motion_angle_deg", cam.motion_angle_deg, -360, 360);
    cam.bit_depth = params::get_int_in_range(pnh, "bit_depth", cam.bit_depth, 8, 16);
    encoding_ = params::get_one_of(pnh, "encoding", encoding_,
                                   {sensor_msgs::image_encodings::MONO8,
                                    sensor_msgs::image_encodings::MONO16,
                                    sensor_msgs::image_encodings::TYPE_32FC1});
    if (encoding_ == sensor_msgs::image_encodings::MONO8 && cam.bit_depth != 8)
      throw InvalidArgument(pnh.resolveName("encoding"), "'mono8'",
                             "needs bit_depth 8 (bit_depth is " + std::to_string(cam.bit_depth) +
                                 "; use mono16 or 32FC1)");
    frame_id_ = params::get_string(pnh, "frame_id", frame_id_);

    // The scene: a file (default: visp-images-data's Solvay) or a generated one.
    const std::string generator =
        params::get_one_of(pnh, "scene_generator", "none", {"none", "texture", "checkerboard", "bars"});
    const double scale = params::get_in_range(pnh, "scene_scale", 1.0, 1e-3, 100.0);
    const int seed = params::get_int_in_range(pnh, "seed", 1, 0, 2147483647);
    s.seed = static_cast<std::uint64_t>(seed);
    if (generator == "none") {
      const std::string path = params::get_string(pnh, "scene", default_scene_path());
      scene_ = load_scene(path, scale);
    } else {
      const cv::Rect roi = cam.effective_roi();
      const int w = params::get_int_in_range(pnh, "scene_width", roi.width + 400, 1, 100000);
      const int h = params::get_int_in_range(pnh, "scene_height", roi.height + 200, 1, 100000);
      scene_ = generate_scene(generator, cv::Size(w, h), s.seed);
    }
    s.center_scene_on_exposure = params::get_bool(pnh, "center_scene_on_exposure", true);
    s.scene_center_x = params::get_double(pnh, "scene_center_x", s.scene_center_x);

    auto noise = [&](const std::string& prefix, NoiseModel& m, double lambda, double sigma) {
      m.lambda = params::get_non_negative(pnh, prefix + "shot_noise_lambda", lambda);
      m.sigma = params::get_non_negative(pnh, prefix + "read_noise_sigma", sigma);
      m.mode = noise_mode_from_string(
          params::get_one_of(pnh, prefix + "noise_mode", "sampled", {"sampled", "alpha"}));
      const bool fixed = params::get_bool(pnh, prefix + "noise_alpha_fixed", false);
      const double alpha = params::get_double(pnh, prefix + "noise_alpha", 1.0);
      m.alpha = fixed ? alpha : NAN;
    };
    noise("", s.noise, 10000.0, 0.002);
    noise("stream_", s.stream_noise, 2000.0, 0.004);

    s.render_mode = render_mode_from_string(
        params::get_one_of(pnh, "render_mode", to_string(s.render_mode), {"fast", "reference"}));
    s.reference_max_step_px = params::get_in_range(pnh, "reference_max_step_px", 0.02, 1e-4, 1.0);
    s.stream_enabled = params::get_bool(pnh, "stream_enabled", true);
    stream_mode_ = stream_mode_from_string(params::get_one_of(
        pnh, "stream_mode", "second_camera", {"second_camera", "pulse_train", "none"}));
    if (!s.stream_enabled) stream_mode_ = StreamMode::None;
    s.stream_rate = params::get_in_range(pnh, "stream_rate", s.stream_rate, 0.1, 10000.0);
    s.stream_exposure = params::get_in_range(pnh, "stream_exposure", s.stream_exposure, 0.0, 1.0);
    s.stream_span = stream_span_from_string(
        params::get_one_of(pnh, "stream_span", to_string(s.stream_span), {"window", "move"}));
    s.stream_margin = params::get_in_range(pnh, "stream_margin", s.stream_margin, 0.0, 100.0);
    // second_camera: a tracking camera's frame; pulse_train: the capture camera's own frames
    s.stream_width = params::get_int_in_range(pnh, "stream_width", 640, 0, 100000);
    s.stream_height = params::get_int_in_range(pnh, "stream_height", 480, 0, 100000);
    if (stream_mode_ == StreamMode::PulseTrain) s.stream_width = s.stream_height = 0;
    try {  // what the ranges above cannot say (camera geometry, stream_exposure <= 1 / rate)
      s.validate();
    } catch (const InvalidArgument& e) {
      throw InvalidArgument(pnh.resolveName(e.parameter()), number(e.value()), e.bound());
    }
    settings_ = s;
    info_ = to_camera_info(cam);  // fixed: full-sensor intrinsics, the ROI in roi (REP 104)
    stream_info_ = to_camera_info(s.stream_camera());
  }

  // ---- pairing of exposure events and executed motions by trajectory id ----
  void on_exposure(const ExposureEvent::ConstPtr& msg) {
    validate_exposure_msg(*msg);  // a bad one is dropped (guarded), never paired
    std::lock_guard<std::mutex> lock(mutex_);
    if (auto job = pending_.add_first(msg->trajectory_id, *msg)) jobs_.push({job->first, job->second});
  }

  void on_executed(const StageTrajectory::ConstPtr& msg) {
    validate_trajectory_msg(*msg);
    std::lock_guard<std::mutex> lock(mutex_);
    if (auto job = pending_.add_second(msg->trajectory_id, *msg)) jobs_.push({job->first, job->second});
  }

  void publish_camera(image_transport::CameraPublisher& pub, const cv::Mat& image,
                      const std_msgs::Header& header, const sensor_msgs::CameraInfo& camera_info) {
    sensor_msgs::CameraInfoPtr info = boost::make_shared<sensor_msgs::CameraInfo>(camera_info);
    info->header = header;
    pub.publish(float_to_image(image, header, encoding_), info);
  }

  void failed(const std::string& what) {
    std::lock_guard<std::mutex> lock(status_mutex_);
    ++failures_;
    last_error_ = what;
  }

  void render_and_publish(const Job& job) {
    const auto t_start = std::chrono::steady_clock::now();
    const ExposureEvent& ev = job.exposure;
    const StageTrajectory& tr = job.executed;
    std::size_t frames = 0;
    try {
      // Nothing is published for an exposure that leaves the samples or the scene.
      const MockCaptureInputs in = mock_capture_inputs(ev, tr);
      const CaptureRenderer capture(scene_, settings_, SampledMotion(tr.t, tr.x), in.t_begin,
                                    in.t_end, tr.spec.x_eps, ev.trajectory_id);
      std_msgs::Header header;
      header.frame_id = frame_id_;
      // The short-exposure stream first.
      try {
        const std::vector<StreamFrameTime> times = stream_frame_times(
            stream_mode_, capture, in.pulses, in.trigger_latency, settings_.stream_exposure);
        for (std::size_t k = 0; k < times.size() && ros::ok(); ++k, ++frames) {
          header.stamp = ros_time_at(tr.header.stamp, times[k].stamp, "stream frame time");
          publish_camera(stream_pub_, capture.stream_frame(k, times[k].centre, times[k].exposure), header,
                       stream_info_);
        }
      } catch (const InvalidArgument& e) {
        NODELET_ERROR_STREAM("mock camera: no frame stream for '" << ev.trajectory_id
                             << "' (stream_mode " << to_string(stream_mode_) << "): "
                             << e.what());
        failed(std::string("stream: ") + e.what());
      }
      // The long exposure, the latent view, and the exposure echo last.
      header.stamp = ev.start;
      publish_camera(camera_pub_, capture.exposure(), header, info_);
      latent_pub_.publish(
          float_to_image(capture.latent(), header, sensor_msgs::image_encodings::TYPE_32FC1));
      ExposureEvent echo = ev;
      echo.header = header;
      exposure_pub_.publish(echo);
      const auto [x_lo, x_hi] = capture.exposure_range();
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
      NODELET_INFO_STREAM("mock camera: '" << ev.trajectory_id << "' exposure "
                          << capture.t_end() - capture.t_begin() << " s over x [" << x_lo << ", "
                          << x_hi << "] mm, " << frames << " stream frames, rendered in "
                          << seconds << " s");
      std::lock_guard<std::mutex> lock(status_mutex_);
      ++captures_;
      stream_frames_ += frames;
      last_render_s_ = seconds;
      last_id_ = ev.trajectory_id;
    } catch (const std::exception& e) {
      NODELET_ERROR_STREAM("mock camera: capture '" << ev.trajectory_id
                           << "' not rendered: " << e.what());
      failed(e.what());
    }
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::size_t pending_exposures = 0, pending_executed = 0, queued = 0;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      pending_exposures = pending_.waiting_first();
      pending_executed = pending_.waiting_second();
      queued = jobs_.stats().waiting;
    }
    std::lock_guard<std::mutex> lock(status_mutex_);
    if (last_error_.empty())
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "rendering");
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "last failure: " + last_error_);
    stat.add("captures rendered", captures_);
    stat.add("failures", failures_);
    stat.add("stream frames", stream_frames_);
    stat.add("last trajectory id", last_id_);
    stat.add("last render time (s)", last_render_s_);
    stat.add("queued captures", queued);
    stat.add("exposure events waiting for motion", pending_exposures);
    stat.add("executed motions waiting for an exposure", pending_executed);
  }

  CaptureRenderSettings settings_;
  StreamMode stream_mode_ = StreamMode::SecondCamera;
  std::string encoding_ = sensor_msgs::image_encodings::MONO16;
  std::string frame_id_ = "camera";
  cv::Mat scene_;
  sensor_msgs::CameraInfo info_, stream_info_;

  std::unique_ptr<image_transport::ImageTransport> it_;
  image_transport::CameraPublisher camera_pub_, stream_pub_;
  image_transport::Publisher latent_pub_;
  ros::Publisher exposure_pub_;
  ros::Subscriber exposure_sub_, executed_sub_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::Timer diag_timer_;

  std::mutex mutex_;  // pending_
  PairByKey<ExposureEvent, StageTrajectory> pending_;  // the last 8 unmatched of each

  std::mutex status_mutex_;
  std::size_t captures_ = 0, failures_ = 0, stream_frames_ = 0;
  double last_render_s_ = 0;
  std::string last_id_, last_error_;
  WorkQueue<Job> jobs_;  // last: its worker uses the members above
};

}  // namespace erfinv_stage

PLUGINLIB_EXPORT_CLASS(erfinv_stage::MockCameraNodelet, nodelet::Nodelet)
