// One capture as the capture coordinator runs it: plan -> position to x0 -> execute -> the
// exposure's image (and the mock's latent view) -> the executed PSF -> the refined PSF -> deblur
// with the PSF used -> publish ~restored -> the move's result -> the other PSFs' restorations
// (the comparison, cancellable) and ~restored_expected -> save.
// The move runs on a thread of its own (it keeps the driver's heartbeat): as soon as the
// exposure event (stage_driver/exposure with the plan's trajectory id) is in, while the move
// still runs, the image wait, the estimate, the deblur and ~restored go ahead, with the executed
// PSF from stage_driver/psf (the trajectory id) or, when it has not come by the move's end, from
// the move's result. Without the early exposure event (a backend that sends it at the end) it
// all starts from the move's result, as before. Either way the move's result is awaited before
// the goal's result, and its failure semantics stay: a move the driver aborted for lateness is
// planned afresh and tried again (up to lateness_retries times), any other failure fails the
// capture, even when ~restored of that attempt has already gone out (the report's retries say
// "after ~restored went out"; a retry publishes its own ~restored). A cancel (or shutdown)
// during the early deblur stops both: Richardson-Lucy between iterations and the move (its
// thread cancels the goal; the nodelet then calls stage_driver/stop).
// phase_ms: move = goal sent -> result (on the move's thread), move_after_exposure = exposure end
// -> the move's result (now mostly after ~restored), image = exposure end -> the image's
// arrival, estimate = waiting for the executed PSF (mid-move: stage_driver/psf; else the move's
// result) and the refined one, then deblur and publish. Each phase is timed into the report's phase_ms (CapturePhaseTimes.msg), all from
// ros::Time::now(): the clock onto which the stage driver maps its CLOCK_MONOTONIC edges, so the
// exposure end (the driver's stamp) and the coordinator's stamps can be subtracted.
// The nodelet owns the ROS wiring (action server, subscriptions, publishers) and hands the
// inputs over (on_*); this class owns the planner and stage driver clients and the waits.
#pragma once

#include <diagnostic_msgs/DiagnosticStatus.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>

#include <opencv2/core.hpp>

#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "erfinv_stage/deconvolution/restore.hpp"
#include "erfinv_stage/experiment/capture_evaluation.hpp"
#include "erfinv_stage/experiment/capture_progress.hpp"
#include "erfinv_stage/ros/inbox.hpp"
#include "erfinv_stage/ros/messages.hpp"
#include "erfinv_stage/ros/stage_driver_client.hpp"

namespace erfinv_stage {

// A capture that cannot go on; the message is the report's reason.
struct CaptureFailed : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The coordinator's timeouts and tolerances (config/coordinator.yaml says what each means).
struct CaptureSequenceConfig {
  double plan_timeout = 5, move_timeout_margin = 10, image_timeout = 10, psf_timeout = 10;
  double stamp_tolerance = 0.005;
  double positioning_speed = 0, positioning_timeout = 30, position_tolerance = 0.001;
  int lateness_retries = 1;
  std::string save_root;
};

class CaptureSequence {
 public:
  struct Hooks {
    std::function<void(const CaptureProgress&)> feedback;
    std::function<bool()> cancel_requested;  // the action client cancelled
    std::function<bool()> stopping;          // the node shuts down
    // ~restored_expected (the planned PSF's restoration) and ~restored (the PSF used)
    std::function<void(const std_msgs::Header&, const cv::Mat&)> publish_expected, publish_restored;
  };

  // `nh`: the namespace of planner/plan, stage_driver/..., joint_states; `joint`: the carriage.
  CaptureSequence(ros::NodeHandle& nh, const std::string& joint, CaptureSequenceConfig config,
                  Hooks hooks);

  // The inputs, from any thread: camera/image_raw, camera/latent, motion_estimator/psf,
  // camera/status, stage_driver/exposure, stage_driver/psf. Each image is stamped with its
  // arrival (ROS time) for phase_ms.image.
  void on_image(const sensor_msgs::ImageConstPtr& msg);
  void on_latent(const sensor_msgs::ImageConstPtr& msg);
  void on_psf(const PSF::ConstPtr& msg);
  void on_exposure(const ExposureEvent::ConstPtr& msg);
  void on_executed_psf(const PSF::ConstPtr& msg);
  void on_camera_status(const diagnostic_msgs::DiagnosticStatus& msg);

  // Runs one capture into `report` (from empty_report()): success and message on success;
  // throws CaptureFailed (or InvalidArgument for a bad goal) saying why, with the report
  // holding what was done. The caller stops the stage on failure (stop_stage).
  void run(const CaptureGoal& goal, const RestoreOptions& defaults, CaptureReport& report);
  void stop_stage();

 private:
  struct Arrived {
    sensor_msgs::ImageConstPtr image;
    ros::Time at;  // when the callback took it
  };
  class MoveInFlight;
  // One exposure restored with the PSF used and published as ~restored.
  struct Restored {
    sensor_msgs::ImageConstPtr image;
    cv::Mat blurred, latent;
    std::vector<NamedPsf> others;  // the PSFs to compare with, expected first
    CaptureEvaluation eval;        // the PSF used's restoration
  };
  void feedback(CapturePhase phase) const { hooks_.feedback(capture_progress(phase)); }
  void check_cancel(const std::string& phase) const;
  // Plans and positions at the plan's x0; the plan in `plan`.
  void plan_and_position(const CaptureGoal& goal, PlanCapture& plan, CaptureReport& report);
  // Runs the move and restores its exposure (mid-move when the exposure event comes early),
  // then awaits the move's result. Throws MoveFailed for a move the driver ran and failed
  // (`published`: ~restored of this attempt went out), CaptureFailed for anything else.
  Restored move_and_restore(const CaptureGoal& goal, const PlanCapture& plan,
                            const RestoreOptions& restore, CaptureReport& report, bool& published);
  // The image of `exposure`, the executed PSF (`executed_psf()`: an empty kernel when the
  // driver sent none), the refined PSF, the deblur and ~restored.
  Restored restore(const CaptureGoal& goal, const PlanCapture& plan, const ExposureEvent& exposure,
                   const std::function<PSF()>& executed_psf, const RestoreOptions& options,
                   CaptureReport& report);
  std::string camera_lost() const;  // a camera/status ERROR since the move began, else ""

  CaptureSequenceConfig config_;
  Hooks hooks_;
  ros::ServiceClient plan_client_;
  std::unique_ptr<StageDriverClient> stage_;

  mutable std::mutex camera_mutex_;
  bool camera_error_ = false;
  std::chrono::steady_clock::time_point camera_error_since_{};  // the newest ERROR status
  std::chrono::steady_clock::time_point move_begin_{};
  std::string camera_error_message_;

  Inbox<Arrived> images_;
  Inbox<sensor_msgs::Image> latents_;
  Inbox<PSF> psfs_;
  Inbox<ExposureEvent> exposures_;
  Inbox<PSF> executed_psfs_;
};

}  // namespace erfinv_stage
