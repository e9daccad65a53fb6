// erfinv_stage/CaptureCoordinatorNodelet: one action goal = plan -> execute -> image ->
// refine PSF -> deblur -> report.
//
//   action  ~capture                 erfinv_stage/Capture (goals while one runs are rejected)
//   uses    planner/plan             erfinv_stage/PlanCapture
//           stage_driver/move_to     erfinv_stage/MoveTo: a positioning move to the plan's x0 first
//                                    when the carriage is not there (feedback phase "positioning")
//           stage_driver/execute     erfinv_stage/ExecuteTrajectory (cancel -> stage to rest)
//           stage_driver/exposure    the exposure event (trajectory id): sent mid-move, it starts
//                                    the image wait, the estimate and the deblur while the move
//                                    still runs (without it: the execute result's exposure)
//           stage_driver/psf         the executed PSF (trajectory id), mid-move or at the end
//                                    (without it by the move's end: the execute result's)
//           joint_states             where the carriage is (joint ~joint_name)
//           camera/image_raw         the long exposure (stamp: exposure start)
//           camera/latent            the sharp view (mock camera only; optional: without it the
//                                    report's MSE/PSNR are NaN and its message says so)
//           camera/status            diagnostic_msgs/DiagnosticStatus (optional; the Aravis camera):
//                                    ERROR before the move fails the capture before anything moves;
//                                    ERROR during it (camera lost) fails it with that reason
//           motion_estimator/psf     the refined PSF (when the goal asks for refinement): measured
//                                    when its F-test beats the executed motion, else the executed
// The baseline is the stage driver's executed PSF (stage_driver/psf, else its execute result); the planned one is
// restored too, for comparison, after ~restored (the PSF used) is out (feedback phase
// "comparing"). The report says which PSF was used (psf_used) and why.
//   publishes ~restored, ~restored_expected (32FC1, the exposure's header), ~report (latched)
//
// Every wait has a timeout (parameters: config/coordinator.yaml, the README's nodelet table); a
// capture that times out or is cancelled stops the stage and fails with the reason. The
// restoration is deconvolution/restore.hpp's, through experiment/capture_evaluation.hpp.
// A move the driver aborted for lateness (an edge later than its abort_lateness_us) is planned
// afresh, positioned and tried again up to ~lateness_retries times; the report counts the
// attempts and gives each retry's figures. The report's phase_ms times every phase (ROS time,
// the clock of the driver's exposure stamps) and exposure end -> ~restored published. The
// move's result is awaited before the goal's result; a move that fails after ~restored went out
// still fails (or, aborted for lateness, retries) the capture (ros/capture_sequence.hpp).
// This nodelet translates (parameters, topics, the action); ros/capture_sequence.hpp runs it.
#include "erfinv_stage/core/heap_retention.hpp"
#include "erfinv_stage/ros/capture_sequence.hpp"

#include <diagnostic_msgs/DiagnosticStatus.h>
#include <image_transport/image_transport.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/image_encodings.h>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/ros/capture_action.hpp"
#include "erfinv_stage/ros/image_conversions.hpp"
#include "erfinv_stage/ros/params.hpp"
#include "erfinv_stage/ros/single_goal_server.hpp"

namespace erfinv_stage {

class CaptureCoordinatorNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    retain_freed_heap_memory();  // process-wide: the manager's image buffers are reused
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    CaptureSequenceConfig c;
    std::string joint_name;
    try {
      c.plan_timeout = params::get_positive(pnh, "plan_timeout", 5.0);
      c.move_timeout_margin = params::get_positive(pnh, "move_timeout_margin", 10.0);
      c.image_timeout = params::get_positive(pnh, "image_timeout", 10.0);
      c.psf_timeout = params::get_positive(pnh, "psf_timeout", 10.0);
      c.stamp_tolerance = params::get_positive(pnh, "stamp_tolerance", 0.005);
      restore_defaults_ = load_restore_options(pnh);
      c.positioning_speed = params::get_non_negative(pnh, "positioning_speed", 0.0);
      c.positioning_timeout = params::get_positive(pnh, "positioning_timeout", 30.0);
      c.position_tolerance = params::get_positive(pnh, "position_tolerance", 0.001);
      joint_name = params::get_string(pnh, "joint_name", "carriage");
      c.lateness_retries = params::get_int_in_range(pnh, "lateness_retries", 1, 0, 3);
      c.save_root = params::get_string(pnh, "save_root", default_save_root());
    } catch (const InvalidArgument& e) {
      NODELET_FATAL_STREAM("coordinator cannot start: " << e.what());
      throw;
    }
    save_root_ = c.save_root;

    image_transport::ImageTransport pit(pnh);
    restored_pub_ = pit.advertise("restored", 1, true);
    restored_expected_pub_ = pit.advertise("restored_expected", 1, true);
    report_pub_ = pnh.advertise<CaptureReport>("report", 1, true);

    CaptureSequence::Hooks hooks;
    hooks.feedback = [this](const CaptureProgress& progress) {
      CaptureFeedback fb;
      fb.phase = to_string(progress.phase);
      fb.progress = progress.fraction;
      server_.publish_feedback(fb);
    };
    hooks.cancel_requested = [this] { return server_.cancel_requested(); };
    hooks.stopping = [this] { return server_.stopping(); };
    hooks.publish_expected = [this](const std_msgs::Header& h, const cv::Mat& image) {
      publish_restored(restored_expected_pub_, h, image);
    };
    hooks.publish_restored = [this](const std_msgs::Header& h, const cv::Mat& image) {
      publish_restored(restored_pub_, h, image);
    };
    sequence_ = std::make_unique<CaptureSequence>(nh, joint_name, c, std::move(hooks));

    image_transport::ImageTransport it(nh);
    image_sub_ = it.subscribe("camera/image_raw", 2, [this](const sensor_msgs::ImageConstPtr& m) {
      sequence_->on_image(m);
    });
    latent_sub_ = it.subscribe("camera/latent", 2, [this](const sensor_msgs::ImageConstPtr& m) {
      sequence_->on_latent(m);
    });
    camera_status_sub_ = nh.subscribe<diagnostic_msgs::DiagnosticStatus>(
        "camera/status", 4,
        [this](const diagnostic_msgs::DiagnosticStatus::ConstPtr& m) { sequence_->on_camera_status(*m); });
    psf_sub_ = nh.subscribe<PSF>("motion_estimator/psf", 4,
                                 [this](const PSF::ConstPtr& m) { sequence_->on_psf(m); });
    exposure_sub_ = nh.subscribe<ExposureEvent>(
        "stage_driver/exposure", 4, [this](const ExposureEvent::ConstPtr& m) { sequence_->on_exposure(m); });
    executed_psf_sub_ = nh.subscribe<PSF>("stage_driver/psf", 4,
                                          [this](const PSF::ConstPtr& m) { sequence_->on_executed_psf(m); });

    // A bad goal is rejected before it runs (bounds of restore.hpp, save_dir within save_root).
    server_.set_validator([this](const CaptureGoal& goal) {
      return capture_goal_problem(goal, restore_defaults_, save_root_);
    });
    server_.start(
        pnh, "capture", [this](const CaptureGoal& goal, CaptureResult& result, std::string& text) {
          return run(goal, result, text);
        },
        [](const std::string& why) {
          CaptureResult result;
          result.report = empty_report();
          result.report.message = why;
          return result;
        },
        "rejected: a capture is already running (one at a time)");
    NODELET_INFO("capture coordinator ready: action %s/capture, save_root %s",
                 pnh.getNamespace().c_str(), save_root_.c_str());
  }

  bool run(const CaptureGoal& goal, CaptureResult& result, std::string& text) {
    CaptureReport& report = result.report = empty_report();
    try {
      sequence_->run(goal, restore_defaults_, report);
      report.success = true;
    } catch (const std::exception& e) {
      report.success = false;
      report.message = e.what();
      sequence_->stop_stage();
    }
    report_pub_.publish(report);
    if (report.success)
      NODELET_INFO_STREAM("capture " << report.trajectory_id << ": " << report.message
                                     << "; exposure end -> restored "
                                     << report.phase_ms.exposure_end_to_restored << " ms");
    else
      NODELET_ERROR_STREAM("capture failed: " << report.message);
    text = report.message;
    return report.success;
  }

  void publish_restored(image_transport::Publisher& pub, const std_msgs::Header& header,
                        const cv::Mat& image) {
    pub.publish(float_to_image(image, header, sensor_msgs::image_encodings::TYPE_32FC1));
  }

  RestoreOptions restore_defaults_;
  std::string save_root_;

  image_transport::Publisher restored_pub_, restored_expected_pub_;
  ros::Publisher report_pub_;
  std::unique_ptr<CaptureSequence> sequence_;  // the subscriptions below feed it
  image_transport::Subscriber image_sub_, latent_sub_;
  ros::Subscriber camera_status_sub_, psf_sub_, exposure_sub_, executed_psf_sub_;
  SingleGoalServer<CaptureAction> server_;  // last: destroyed first, it waits for a running capture
};

}  // namespace erfinv_stage

PLUGINLIB_EXPORT_CLASS(erfinv_stage::CaptureCoordinatorNodelet, nodelet::Nodelet)
