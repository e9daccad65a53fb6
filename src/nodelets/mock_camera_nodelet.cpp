// erfinv_stage/MockCameraNodelet: what a camera on the carriage would record, rendered from the
// stage driver's executed (mock: ground-truth) motion and exposure events, so that the whole
// system runs with no hardware. A real camera driver publishes the same topics.
//
// Inputs (public handle, relative names, remappable):
//   stage_driver/exposure   erfinv_stage/ExposureEvent (trigger: start, end, trajectory id)
//   stage_driver/executed   erfinv_stage/StageTrajectory (dense samples, header.stamp = ROS time
//                           of t = 0 of the samples): the whole move
//   stage_driver/exposed_motion  the same up to just past the exposure end, sent mid-move
//                           (optional; the mock stage's ~exposed_ground_truth)
//   stage_driver/motion_slice  the motion in slices while the move runs (optional; the mock
//                           stage's ~ground_truth_slice, ros/mock_stream_slices.hpp)
// Two worker threads (never the callback thread) render and publish: one the long exposure as
// soon as the event and a motion (the early one, or the whole) are there
// (ros/mock_capture_jobs.hpp), the other the stream: second_camera, stream_span window, each
// frame as soon as the slices reach its exposure end; else (no or broken slices, pulse_train,
// span move) the frames not yet out once the whole move's motion is (public handle,
// image_transport names):
//   camera/image_raw + camera/camera_info  the long exposure over [start, end] with the noise model,
//                        quantized to ~bit_depth, stamped at the exposure start, frame ~frame_id;
//   camera/latent        the sharp view (32FC1, noiseless, unquantized) at the plan's x_eps (the
//                        motion's spec), same stamp. The scene is fixed in the world for the
//                        capture, its centre seen from x_eps: known before the move, so the
//                        frames before the exposure, the exposure and the latent view agree;
//   short frames (~stream_mode, imaging/stream_mode.hpp):
//     second_camera: tracking_camera/image_raw + camera_info, frame ~tracking_camera/frame_id:
//                        the tracking camera (its own intrinsics and mount, ~tracking_camera/*,
//                        imaging/tracking_camera.hpp; static tf ~frame_id -> its frame) at
//                        ~stream_rate during the move (the exposure window +- ~stream_margin, or
//                        the whole move), ~stream_exposure long, stamped at their centre;
//     pulse_train:   stream/image_raw + camera_info, the capture camera: one frame per frame
//                        pulse of the event, stamped at the pulse centre;
//     none:          no stream;
//   camera/exposure      the ExposureEvent echoed (trajectory id, same stamp). Published last,
//                        once the exposure and the stream's last frame are out.
// Stream subscribers must queue a capture's frames (a burst without slices): ~stream_rate * span,
// e.g. 120 for the default window. The log and diagnostics give each capture's published -
// exposure end per frame (p50 / p99 / max, count over 5 ms). Image formation:
// imaging/capture_renderer.hpp (B = K (x) L at px_per_mm = focal_length_px / working_distance_mm
// and ~motion_angle_deg; the deblur must use the same angle). An exposure that would leave the
// scene is refused saying by how much; a stream frame that would: no more frames of it (after
// the move: none), the exposure is still published. Parameters: config/mock_camera.yaml,
// config/tracking_camera.yaml (ros/mock_camera_params.hpp, the README's nodelet table), checked
// at start-up (a bad value stops the nodelet naming it).
#include "erfinv_stage/core/heap_retention.hpp"
#include "erfinv_stage/ros/conversions.hpp"

#include <diagnostic_updater/diagnostic_updater.h>
#include <image_transport/image_transport.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/image_encodings.h>

#include <tf2_ros/static_transform_broadcaster.h>

#include <chrono>
#include <memory>
#include <mutex>
#include <optional>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/imaging/capture_renderer.hpp"
#include "erfinv_stage/ros/guarded.hpp"
#include "erfinv_stage/ros/image_conversions.hpp"
#include "erfinv_stage/ros/mock_camera_params.hpp"
#include "erfinv_stage/ros/mock_capture_inputs.hpp"
#include "erfinv_stage/ros/mock_capture_jobs.hpp"
#include "erfinv_stage/ros/mock_stream_renderer.hpp"
#include "erfinv_stage/ros/mock_stream_slices.hpp"
#include "erfinv_stage/ros/realtime_receiver.hpp"
#include "erfinv_stage/ros/ros_time.hpp"
#include "erfinv_stage/ros/work_queue.hpp"
#include "erfinv_stage/timing/pi_mutex.hpp"

namespace erfinv_stage {

class MockCameraNodelet : public nodelet::Nodelet {
 public:
  ~MockCameraNodelet() override {
    slice_sub_.shutdown(), receiver_.reset();  // no slice callback after this
    stream_jobs_.stop(), exposure_jobs_.stop();
  }

 private:
  void onInit() override {
    retain_freed_heap_memory();  // process-wide: the manager's image buffers are reused
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    try {
      p_ = load_mock_camera_params(pnh);
    } catch (const std::exception& e) {
      NODELET_FATAL_STREAM("mock camera cannot start: " << e.what());
      throw;
    }
    slices_.emplace(p_.settings, p_.stream_mode);
    stream_.emplace(p_);
    publish_frame_ = [this](const cv::Mat& frame, const std_msgs::Header& header) {
      publish_camera(stream_pub_, frame, header, stream_info_,
                     p_.settings.tracking ? p_.tracking_encoding : p_.encoding);
    };
    // Fixed camera infos: full-sensor intrinsics, the ROI in roi (REP 104).
    info_ = to_camera_info(p_.settings.camera);
    it_ = std::make_unique<image_transport::ImageTransport>(nh);
    camera_pub_ = it_->advertiseCamera("camera/image_raw", 4);
    if (p_.settings.tracking) {  // second_camera: its own topic, camera info and frame
      stream_info_ = to_camera_info(p_.settings.tracking->camera);
      stream_pub_ = it_->advertiseCamera("tracking_camera/image_raw", p_.stream_queue_size);
      geometry_msgs::TransformStamped mount = tracking_camera_transform(p_);
      mount.header.stamp = ros::Time::now();
      static_tf_.sendTransform(mount);
    } else {
      stream_info_ = info_;
      stream_pub_ = it_->advertiseCamera("stream/image_raw", p_.stream_queue_size);
    }
    latent_pub_ = it_->advertise("camera/latent", 4);
    exposure_pub_ = nh.advertise<ExposureEvent>("camera/exposure", 16);

    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    updater_->setHardwareID("mock_camera");
    updater_->add("mock camera", this, &MockCameraNodelet::diagnose);
    diag_timer_ = nh.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) { updater_->update(); });

    exposure_jobs_.start({}, [this](MockCaptureJob& job) { render_exposure(job.exposure, *job.exposure_motion); });
    WorkQueue<MockStreamJob>::Options stream_options;
    stream_options.on_start = [this] {  // at stream_realtime_priority, or a warning
      bool raised = false;
      const std::string sched = raise_thread(p_.stream_realtime_priority, &raised);
      if (!raised) NODELET_WARN_STREAM("mock camera: the stream worker runs at normal priority: " << sched);
      std::lock_guard<std::mutex> lock(status_mutex_);
      stream_sched_ = sched;
    };
    stream_jobs_.start(stream_options, [this](MockStreamJob& job) { render_stream(job); });
    // From the stage manager over TCP, without Nagle's algorithm: it held small messages (a
    // slice, the exposure) up to 40 ms.
    const ros::TransportHints no_delay = ros::TransportHints().tcpNoDelay();
    exposure_sub_ = nh.subscribe<ExposureEvent>("stage_driver/exposure", 16, guarded_callback<ExposureEvent>(
        "mock camera: stage_driver/exposure", [this](const auto& m) { on_exposure(m); }), ros::VoidConstPtr(), no_delay);
    executed_sub_ = nh.subscribe<StageTrajectory>("stage_driver/executed", 4, guarded_callback<StageTrajectory>(
        "mock camera: stage_driver/executed", [this](const auto& m) { on_executed(m); }));
    exposed_sub_ = nh.subscribe<StageTrajectory>("stage_driver/exposed_motion", 4, guarded_callback<StageTrajectory>(
        "mock camera: stage_driver/exposed_motion", [this](const auto& m) { on_exposed_motion(m); }),
        ros::VoidConstPtr(), no_delay);
    if (p_.settings.tracking && p_.settings.stream_span == StreamSpan::Window) {  // else unused
      // ~2 s of 1 ms slices: a lost one (a gap) sends the rest of the stream after the move.
      // Received at the stream worker's priority, the manager's network thread too.
      receiver_ = std::make_unique<RealtimeReceiver>(p_.stream_realtime_priority, true);
      slice_sub_ = receiver_->subscribe<StageTrajectory>(nh, "stage_driver/motion_slice", 2000, guarded_callback<StageTrajectory>(
          "mock camera: stage_driver/motion_slice", [this](const auto& m) { on_slice(m); }), no_delay);
    }
    NODELET_INFO_STREAM("mock camera ready: " << describe(p_));
  }

  // ---- exposure events and motions, keyed by trajectory id (callers hold mutex_) ----
  void dispatch(std::optional<MockCaptureJob> job) {
    if (!job) return;
    if (job->exposure_motion) exposure_jobs_.push({job->exposure, job->exposure_motion, nullptr});
    if (job->stream_motion)
      stream_jobs_.push({std::nullopt, MockCaptureJob{job->exposure, nullptr, job->stream_motion},
                         slices_->close(*job->stream_motion)});
  }
  void on_exposure(const ExposureEvent::ConstPtr& msg) {
    validate_exposure_msg(*msg);  // a bad one is dropped (guarded), never paired
    std::lock_guard<PiMutex> lock(mutex_);
    dispatch(pending_.add_exposure(*msg));
  }
  void on_executed(const StageTrajectory::ConstPtr& msg) {
    validate_trajectory_msg(*msg);
    std::lock_guard<PiMutex> lock(mutex_);
    dispatch(pending_.add_motion(*msg));
  }
  void on_exposed_motion(const StageTrajectory::ConstPtr& msg) {
    validate_trajectory_msg(*msg);
    std::lock_guard<PiMutex> lock(mutex_);
    dispatch(pending_.add_exposed_motion(*msg));
  }
  void on_slice(const StageTrajectory::ConstPtr& msg) {
    validate_trajectory_msg(*msg);
    std::string stopped;
    std::lock_guard<PiMutex> lock(mutex_);
    if (auto batch = slices_->add_slice(*msg, &stopped)) stream_jobs_.push({std::move(batch), std::nullopt, {}});
    if (!stopped.empty())
      NODELET_WARN_STREAM("mock camera: '" << msg->trajectory_id << "': motion slices not used ("
                          << stopped << "): the rest of the stream comes after the move");
  }

  static void publish_camera(image_transport::CameraPublisher& pub, const cv::Mat& image,
                             const std_msgs::Header& header, const sensor_msgs::CameraInfo& fixed,
                             const std::string& encoding) {
    sensor_msgs::CameraInfoPtr info = boost::make_shared<sensor_msgs::CameraInfo>(fixed);
    info->header = header;
    pub.publish(float_to_image(image, header, encoding), info);
  }

  void failed(const std::string& what) {
    std::lock_guard<std::mutex> lock(status_mutex_);
    ++failures_;
    last_error_ = what;
  }

  // The long exposure and the latent view (nothing for an exposure off the samples or the scene).
  void render_exposure(const ExposureEvent& ev, const StageTrajectory& tr) {
    const auto t_start = std::chrono::steady_clock::now();
    try {
      const MockCaptureInputs in = mock_capture_inputs(ev, tr);
      const CaptureRenderer capture(p_.scene, p_.settings, SampledMotion(tr.t, tr.x), in.t_begin,
                                    in.t_end, tr.spec.x_eps, ev.trajectory_id);
      std_msgs::Header header;
      header.frame_id = p_.frame_id;
      header.stamp = ev.start;
      publish_camera(camera_pub_, capture.exposure(), header, info_, p_.encoding);
      latent_pub_.publish(
          float_to_image(capture.latent(), header, sensor_msgs::image_encodings::TYPE_32FC1));
      const auto [x_lo, x_hi] = capture.exposure_range();
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
      NODELET_INFO_STREAM("mock camera: '" << ev.trajectory_id << "' exposure "
                          << capture.t_end() - capture.t_begin() << " s over x [" << x_lo << ", "
                          << x_hi << "] mm rendered in " << seconds << " s");
      std::lock_guard<std::mutex> lock(status_mutex_);
      ++captures_;
      last_render_s_ = seconds;
      last_id_ = ev.trajectory_id;
    } catch (const std::exception& e) {
      NODELET_ERROR_STREAM("mock camera: capture '" << ev.trajectory_id << "' not rendered: " << e.what());
      failed(e.what());
      return;  // no echo: the capture has no exposure
    }
    std::optional<ExposureEvent> echo;
    {
      std::lock_guard<PiMutex> lock(mutex_);
      echo = echo_.exposure_out(ev);
    }
    if (echo) publish_echo(*echo);
  }

  void publish_echo(ExposureEvent echo) {
    echo.header.frame_id = p_.frame_id, echo.header.stamp = echo.start;
    exposure_pub_.publish(echo);
  }

  // The stream worker: frames from slices, or the whole motion's (the rest, or all as before).
  void render_stream(MockStreamJob& job) {
    const std::string id = job.batch ? job.batch->trajectory_id : job.whole->exposure.trajectory_id;
    bool complete = true;
    try {
      if (job.batch || job.rest.from_slices) {
        if (!job.rest.mismatch.empty())
          NODELET_WARN_STREAM("mock camera: '" << id << "': " << job.rest.mismatch << " (frames already out stay)");
        complete = stream_->publish(job.batch ? *job.batch : job.rest.batch, publish_frame_);
      } else {
        stream_->publish_whole(job.whole->exposure, *job.whole->stream_motion, publish_frame_);
      }
    } catch (const std::exception& e) {
      NODELET_ERROR_STREAM("mock camera: no more stream frames for '" << id << "' (stream_mode "
                           << to_string(p_.stream_mode) << "): " << e.what());
      failed(std::string("stream: ") + e.what());
      std::lock_guard<PiMutex> lock(mutex_);
      slices_->abandon(id);
    }
    if (!complete) return;
    const MockStreamRenderer::Summary done = stream_->finish(id);
    NODELET_INFO_STREAM("mock camera: '" << id << "' " << done.line);
    std::optional<ExposureEvent> echo;
    {
      std::lock_guard<PiMutex> lock(mutex_);
      echo = echo_.stream_out(id);
    }
    {
      std::lock_guard<std::mutex> lock(status_mutex_);
      stream_frames_ += done.frames;
      stream_late_ = done.late;
    }
    if (echo) publish_echo(*echo);
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::size_t pending_exposures = 0, pending_executed = 0, queued = 0;
    {
      std::lock_guard<PiMutex> lock(mutex_);
      pending_exposures = pending_.exposures_waiting();
      pending_executed = pending_.motions_waiting();
      queued = exposure_jobs_.stats().waiting + stream_jobs_.stats().waiting;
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
    stat.add("last stream: published - exposure end p99 (ms)", stream_late_.p99_us * 1e-3);
    stat.add("last stream: frames over 5 ms", stream_late_.over_threshold);
    stat.add("stream worker", stream_sched_);
    stat.add("slices", receiver_ ? receiver_->status() : std::string("not used"));
    stat.add("queued jobs", queued);
    stat.add("exposure events waiting for motion", pending_exposures);
    stat.add("executed motions waiting for an exposure", pending_executed);
  }

  MockCameraParams p_;
  sensor_msgs::CameraInfo info_, stream_info_;
  tf2_ros::StaticTransformBroadcaster static_tf_;

  std::unique_ptr<image_transport::ImageTransport> it_;
  image_transport::CameraPublisher camera_pub_, stream_pub_;
  image_transport::Publisher latent_pub_;
  ros::Publisher exposure_pub_;
  ros::Subscriber exposure_sub_, executed_sub_, exposed_sub_, slice_sub_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::Timer diag_timer_;

  std::unique_ptr<RealtimeReceiver> receiver_;  // the slices' callbacks (stopped first)
  PiMutex mutex_;  // pending_, slices_, echo_: the slices' receiver may be real-time
  MockCaptureJobs pending_;  // the last 8 unfinished captures
  std::optional<MockStreamSlices> slices_;
  MockCaptureEcho echo_;

  std::mutex status_mutex_;
  std::size_t captures_ = 0, failures_ = 0, stream_frames_ = 0;
  double last_render_s_ = 0;
  LatenessStats stream_late_;
  std::string last_id_, last_error_, stream_sched_;
  std::optional<MockStreamRenderer> stream_;  // the stream worker's
  MockStreamRenderer::Publish publish_frame_;
  // Last: their workers use the members above. Two, so the long exposure never holds up a frame.
  WorkQueue<MockCaptureJob> exposure_jobs_;
  WorkQueue<MockStreamJob> stream_jobs_;
};

}  // namespace erfinv_stage

PLUGINLIB_EXPORT_CLASS(erfinv_stage::MockCameraNodelet, nodelet::Nodelet)
