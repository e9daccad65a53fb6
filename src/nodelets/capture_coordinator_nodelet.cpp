// erfinv_stage/CaptureCoordinatorNodelet: one action goal = plan -> execute -> image ->
// refine PSF -> deblur -> report.
//
//   action  ~capture                 erfinv_stage/Capture (goals while one runs are rejected)
//   uses    planner/plan             erfinv_stage/PlanCapture
//           stage_driver/move_to     erfinv_stage/MoveTo: a positioning move to the plan's x0 first
//                                    when the carriage is not there (feedback phase "positioning")
//           stage_driver/execute     erfinv_stage/ExecuteTrajectory (cancel -> stage to rest)
//           joint_states             where the carriage is (joint ~joint_name)
//           camera/image_raw         the long exposure (stamp: exposure start)
//           camera/latent            the sharp view (mock camera only; optional)
//           motion_estimator/psf     the refined PSF (when the goal asks for refinement)
//   publishes ~restored, ~restored_expected (32FC1, the exposure's header), ~report (latched)
//
// Every wait has a timeout (parameters below); a capture that times out or is cancelled
// stops the stage and fails with the reason. A move the driver aborted for lateness (an edge
// later than its abort_lateness_us) is positioned and tried again up to ~lateness_retries
// times; the report counts the attempts and gives each retry's figures.
#include "erfinv_stage/ros/conversions.hpp"

#include <erfinv_stage/MoveTo.h>

#include <actionlib/client/simple_action_client.h>
#include <actionlib/server/action_server.h>
#include <cv_bridge/cv_bridge.h>
#include <image_transport/image_transport.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/image_encodings.h>
#include <sensor_msgs/JointState.h>
#include <std_srvs/Trigger.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <mutex>
#include <thread>

#include "erfinv_stage/experiment/capture_evaluation.hpp"
#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/ros/params.hpp"

namespace erfinv_stage {

namespace {

// A capture that cannot go on; the message is the report's reason.
struct CaptureFailed : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The last few messages of one topic, for a worker that waits for a matching one.
template <class Msg>
class Inbox {
 public:
  explicit Inbox(std::size_t capacity = 8) : capacity_(capacity) {}
  void push(const boost::shared_ptr<const Msg>& msg) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      items_.push_back(msg);
      while (items_.size() > capacity_) items_.pop_front();
    }
    changed_.notify_all();
  }
  void clear() {
    std::lock_guard<std::mutex> lock(mutex_);
    items_.clear();
  }
  // The newest message for which `match` holds, waiting until `deadline` (wall time) or until
  // `stop()` says to give up. Null when none came.
  boost::shared_ptr<const Msg> wait(const std::function<bool(const Msg&)>& match,
                                    std::chrono::steady_clock::time_point deadline,
                                    const std::function<bool()>& stop) {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      for (auto it = items_.rbegin(); it != items_.rend(); ++it)
        if (match(**it)) return *it;
      if (stop() || std::chrono::steady_clock::now() >= deadline) return nullptr;
      changed_.wait_for(lock, std::chrono::milliseconds(20));
    }
  }

 private:
  std::size_t capacity_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<boost::shared_ptr<const Msg>> items_;
};

cv::Mat image_to_float(const sensor_msgs::Image& msg) {
  cv_bridge::CvImageConstPtr cv = cv_bridge::toCvCopy(msg);
  cv::Mat gray = cv->image;
  if (gray.channels() == 3) cv::cvtColor(gray, gray, cv::COLOR_BGR2GRAY);
  if (gray.channels() != 1)
    throw CaptureFailed("the exposure has " + std::to_string(gray.channels()) + " channels");
  double scale = 1.0;
  if (gray.depth() == CV_8U) scale = 1.0 / 255.0;
  if (gray.depth() == CV_16U) scale = 1.0 / 65535.0;
  cv::Mat out;
  gray.convertTo(out, CV_32F, scale);
  return out;
}

cv::Mat psf_kernel(const PSF& msg) { return from_msg(msg).kernel; }

}  // namespace

class CaptureCoordinatorNodelet : public nodelet::Nodelet {
  using Server = actionlib::ActionServer<CaptureAction>;
  using GoalHandle = Server::GoalHandle;
  using StageClient = actionlib::SimpleActionClient<ExecuteTrajectoryAction>;

 public:
  ~CaptureCoordinatorNodelet() override {
    shutting_down_ = true;
    if (worker_.joinable()) worker_.join();
  }

 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    try {
      plan_timeout_ = params::get_positive(pnh, "plan_timeout", 5.0);
      move_timeout_margin_ = params::get_positive(pnh, "move_timeout_margin", 10.0);
      image_timeout_ = params::get_positive(pnh, "image_timeout", 10.0);
      psf_timeout_ = params::get_positive(pnh, "psf_timeout", 10.0);
      stamp_tolerance_ = params::get_positive(pnh, "stamp_tolerance", 0.005);
      default_iterations_ = params::get_int_in_range(pnh, "iterations", 30, 1, 100000);
      default_boundary_ = params::get_one_of(pnh, "boundary", "symmetric",
                                             {"zero", "symmetric", "periodic", "taper"});
      threads_ = params::get_int_in_range(pnh, "threads", 0, 0, 256);
      positioning_speed_ = params::get_non_negative(pnh, "positioning_speed", 0.0);
      positioning_timeout_ = params::get_positive(pnh, "positioning_timeout", 30.0);
      position_tolerance_ = params::get_positive(pnh, "position_tolerance", 0.001);
      joint_name_ = params::get_string(pnh, "joint_name", "carriage");
      lateness_retries_ = params::get_int_in_range(pnh, "lateness_retries", 1, 0, 3);
    } catch (const InvalidArgument& e) {
      NODELET_FATAL_STREAM("coordinator cannot start: " << e.what());
      throw;
    }

    image_transport::ImageTransport it(nh);
    image_sub_ = it.subscribe("camera/image_raw", 2, [this](const sensor_msgs::ImageConstPtr& m) {
      images_.push(m);
    });
    latent_sub_ = it.subscribe("camera/latent", 2, [this](const sensor_msgs::ImageConstPtr& m) {
      latents_.push(m);
    });
    psf_sub_ = nh.subscribe<PSF>("motion_estimator/psf", 4,
                                 [this](const PSF::ConstPtr& m) { psfs_.push(m); });
    joint_sub_ = nh.subscribe<sensor_msgs::JointState>(
        "joint_states", 10, [this](const sensor_msgs::JointState::ConstPtr& m) { on_joint_state(*m); });
    plan_client_ = nh.serviceClient<PlanCapture>("planner/plan");
    move_client_ = nh.serviceClient<MoveTo>("stage_driver/move_to");
    stop_client_ = nh.serviceClient<std_srvs::Trigger>("stage_driver/stop");
    stage_ = std::make_unique<StageClient>(nh, "stage_driver/execute", false);

    image_transport::ImageTransport pit(pnh);
    restored_pub_ = pit.advertise("restored", 1, true);
    restored_expected_pub_ = pit.advertise("restored_expected", 1, true);
    report_pub_ = pnh.advertise<CaptureReport>("report", 1, true);

    server_ = std::make_unique<Server>(
        pnh, "capture", [this](GoalHandle gh) { on_goal(gh); },
        [this](GoalHandle gh) { on_cancel(gh); }, false);
    server_->start();
    NODELET_INFO("capture coordinator ready: action %s/capture", pnh.getNamespace().c_str());
  }

  void on_goal(GoalHandle gh) {
    std::lock_guard<std::mutex> lock(goal_mutex_);
    if (busy_) {
      CaptureResult result;
      result.report.success = false;
      result.report.message = "rejected: a capture is already running (one at a time)";
      NODELET_WARN_STREAM(result.report.message);
      gh.setRejected(result, result.report.message);
      return;
    }
    if (worker_.joinable()) worker_.join();
    busy_ = true;
    cancel_requested_ = false;
    current_ = gh;
    gh.setAccepted();
    worker_ = std::thread([this, gh]() mutable { run(gh); });
  }

  void on_cancel(GoalHandle gh) {
    std::lock_guard<std::mutex> lock(goal_mutex_);
    if (busy_ && gh == current_) cancel_requested_ = true;
  }

  void on_joint_state(const sensor_msgs::JointState& js) {
    for (std::size_t i = 0; i < js.name.size() && i < js.position.size(); ++i)
      if (js.name[i] == joint_name_) {
        std::lock_guard<std::mutex> lock(position_mutex_);
        carriage_mm_ = js.position[i] / kMetresPerMm;
        have_position_ = true;
      }
  }

  bool stopping() const { return cancel_requested_ || shutting_down_ || !ros::ok(); }

  void feedback(GoalHandle& gh, const std::string& phase, double progress) {
    CaptureFeedback fb;
    fb.phase = phase;
    fb.progress = progress;
    gh.publishFeedback(fb);
  }

  void run(GoalHandle gh) {
    CaptureResult result;
    CaptureReport& report = result.report;
    report.mse_blurred = report.mse_restored_expected = report.mse_restored_refined = NAN;
    report.psnr_blurred = report.psnr_restored_expected = report.psnr_restored_refined = NAN;
    try {
      capture(gh, *gh.getGoal(), report);
      report.success = true;
    } catch (const std::exception& e) {
      report.success = false;
      report.message = e.what();
      stop_stage();
    }
    report_pub_.publish(report);
    {
      std::lock_guard<std::mutex> lock(goal_mutex_);
      if (report.success) {
        gh.setSucceeded(result, report.message);
      } else if (cancel_requested_) {
        gh.setCanceled(result, report.message);
      } else {
        gh.setAborted(result, report.message);
      }
      busy_ = false;
    }
    if (report.success)
      NODELET_INFO_STREAM("capture " << report.trajectory_id << ": " << report.message);
    else
      NODELET_ERROR_STREAM("capture failed: " << report.message);
  }

  void check_cancel(const std::string& phase) const {
    if (cancel_requested_) throw CaptureFailed("cancelled by the client during " + phase);
    if (shutting_down_ || !ros::ok()) throw CaptureFailed("shutting down during " + phase);
  }

  void capture(GoalHandle& gh, const CaptureGoal& goal, CaptureReport& report) {
    // ---- planning ----
    feedback(gh, "planning", 0.0);
    if (!plan_client_.waitForExistence(ros::Duration(plan_timeout_)))
      throw CaptureFailed("planning: service " + plan_client_.getService() + " not available within " +
                          number(plan_timeout_) + " s");
    PlanCapture plan;
    plan.request.spec = goal.spec;
    if (!plan_client_.call(plan))
      throw CaptureFailed("planning: the call to " + plan_client_.getService() + " failed");
    if (!plan.response.success) throw CaptureFailed("planning: " + plan.response.message);
    const StageTrajectory& traj = plan.response.trajectory;
    report.trajectory_id = traj.trajectory_id;
    report.profile = traj.spec.profile;
    report.delta = traj.delta;
    report.t_final = traj.t_final;
    report.control_effort = traj.control_effort;
    check_cancel("planning");

    // ---- positioning, moving and exposing; a move aborted for lateness is tried again ----
    ExecuteTrajectoryResultConstPtr moved;
    for (report.attempts = 1;; ++report.attempts) {
      position_at(gh, traj.x.front());
      check_cancel("positioning");
      moved = execute(gh, traj);
      report.timing = moved->timing;
      if (moved->success) break;
      if (!moved->timing.aborted_late) throw CaptureFailed("moving: " + moved->message);
      const std::string why = "aborted for lateness (" + lateness_figures(moved->timing) + "): " +
                              moved->message;
      if (static_cast<int>(report.attempts) > lateness_retries_)
        throw CaptureFailed("moving: attempt " + std::to_string(report.attempts) + " of " +
                            std::to_string(lateness_retries_ + 1) + " " + why);
      report.retries.push_back("attempt " + std::to_string(report.attempts) + " " + why);
      NODELET_WARN_STREAM("capture " << traj.trajectory_id << ": RETRY: attempt " << report.attempts
                                     << " " << why << "; trying again (lateness_retries "
                                     << lateness_retries_ << ")");
      std::lock_guard<std::mutex> lock(position_mutex_);
      carriage_mm_ = moved->final_position;  // where the stop ramp left it
      have_position_ = true;
    }
    report.timing = moved->timing;
    report.exposure = moved->exposure;

    // ---- image ----
    feedback(gh, "exposing", 0.62);
    const ros::Time start = moved->exposure.start;
    auto stamped_at_start = [&](const sensor_msgs::Image& m) {
      return std::abs((m.header.stamp - start).toSec()) <= stamp_tolerance_;
    };
    auto within = [](double seconds) {
      return std::chrono::steady_clock::now() +
             std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                 std::chrono::duration<double>(seconds));
    };
    auto stop = [this] { return stopping(); };
    const auto image = images_.wait(stamped_at_start, within(image_timeout_), stop);
    check_cancel("exposing");
    if (!image)
      throw CaptureFailed("image: no exposure on camera/image_raw stamped at the exposure start " +
                          number(start.toSec()) + " s within " + number(image_timeout_) +
                          " s of the move's end");
    const cv::Mat blurred = image_to_float(*image);
    // The mock camera's latent view comes with the exposure; a real camera has none.
    const auto latent_msg = latents_.wait(
        [&](const sensor_msgs::Image& m) {
          return m.header.stamp >= start - ros::Duration(stamp_tolerance_) &&
                 m.header.stamp <= moved->exposure.end + ros::Duration(stamp_tolerance_);
        },
        within(0.5), stop);
    cv::Mat latent;
    if (latent_msg) latent = image_to_float(*latent_msg);
    if (!latent.empty() && latent.size() != blurred.size()) latent.release();

    // ---- estimating ----
    feedback(gh, "estimating", 0.7);
    cv::Mat refined;
    std::string refined_source;
    report.psf_sources.push_back("expected");
    if (goal.refine_psf) {
      const auto psf = psfs_.wait(
          [&](const PSF& m) { return m.trajectory_id == traj.trajectory_id; },
          within(psf_timeout_), stop);
      check_cancel("estimating");
      if (!psf)
        throw CaptureFailed("estimating: no PSF on motion_estimator/psf for trajectory " +
                            traj.trajectory_id + " within " + number(psf_timeout_) + " s");
      if (psf->fallback) {
        report.psf_sources.push_back("fallback: " + psf->fallback_reason);
      } else {
        refined = psf_kernel(*psf);
        refined_source = to_string(psf_source_from_msg(psf->source));
        report.psf_sources.push_back(refined_source);
      }
    }

    // ---- deblurring ----
    feedback(gh, "deblurring", 0.8);
    RlOptions rl;
    rl.iterations = goal.iterations > 0 ? static_cast<int>(goal.iterations) : default_iterations_;
    rl.boundary = parse_rl_boundary(goal.boundary.empty() ? default_boundary_ : goal.boundary);
    rl.damping = goal.damping;
    rl.accelerate = goal.accelerate;
    rl.threads = threads_;
    validate(rl);
    const CaptureEvaluation eval = evaluate_capture(
        blurred, latent, psf_kernel(plan.response.psf), "expected", refined, refined_source, rl);
    check_cancel("deblurring");
    report.mse_blurred = eval.mse_blurred;
    report.psnr_blurred = eval.psnr_blurred;
    report.mse_restored_expected = eval.restorations.front().mse;
    report.psnr_restored_expected = eval.restorations.front().psnr;
    if (eval.restorations.size() > 1) {
      report.mse_restored_refined = eval.restorations.back().mse;
      report.psnr_restored_refined = eval.restorations.back().psnr;
    }
    publish_restored(restored_expected_pub_, image->header, eval.restorations.front().image);
    publish_restored(restored_pub_, image->header, eval.restorations.back().image);

    if (!goal.save_dir.empty())
      report.saved_files = save_capture_images(goal.save_dir, blurred, latent, eval);
    feedback(gh, "done", 1.0);
    report.message = "captured " + report.profile + " in " + number(report.t_final) +
                     " s; restored with " + eval.restorations.back().psf_source + " PSF";
    if (report.attempts > 1)
      report.message += "; RETRIED: the move took " + std::to_string(report.attempts) +
                        " attempts (" + report.retries.front() + ")";
  }

  // Runs `traj` on stage_driver/execute and returns the driver's result (success or not); throws
  // on a cancel, a timeout or a missing server (the stage is stopped first).
  ExecuteTrajectoryResultConstPtr execute(GoalHandle& gh, const StageTrajectory& traj) {
    feedback(gh, "moving", 0.05);
    if (!stage_->waitForServer(ros::Duration(plan_timeout_)))
      throw CaptureFailed("moving: action stage_driver/execute not available within " +
                          number(plan_timeout_) + " s");
    images_.clear();
    latents_.clear();
    psfs_.clear();
    ExecuteTrajectoryGoal stage_goal;
    stage_goal.trajectory = traj;
    stage_->sendGoal(
        stage_goal, StageClient::SimpleDoneCallback(), StageClient::SimpleActiveCallback(),
        // by value: a late feedback must not reach this frame after it has returned.
        // Exposing: the driver's plan time lies in the exposure window; progress: edges played.
        [this, gh, start = traj.exposure_start, end = traj.exposure_end](
            const ExecuteTrajectoryFeedbackConstPtr& fb) mutable {
          const bool exposing = fb->t >= start && fb->t <= end;
          feedback(gh, exposing ? "exposing" : "moving", 0.05 + 0.55 * fb->progress);
        });
    const auto move_deadline = std::chrono::steady_clock::now() +
                               std::chrono::duration<double>(traj.t_final + move_timeout_margin_);
    while (!stage_->getState().isDone()) {
      if (stopping()) {
        stage_->cancelGoal();  // the driver brings the stage to rest within its limits
        stage_->waitForResult(ros::Duration(move_timeout_margin_));
        check_cancel("moving");
      }
      if (std::chrono::steady_clock::now() > move_deadline) {
        stage_->cancelGoal();
        stage_->waitForResult(ros::Duration(move_timeout_margin_));
        throw CaptureFailed("moving: the stage did not finish within t_f + " +
                            number(move_timeout_margin_) + " s");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    const auto moved = stage_->getResult();
    if (!moved) throw CaptureFailed("moving: no result from stage_driver/execute");
    return moved;
  }

  static std::string lateness_figures(const TimingStats& t) {
    return "lateness p99 " + number(t.p99_us) + " us, max " + number(t.max_us) + " us over " +
           std::to_string(t.edges) + " edges; abort_lateness_us " + number(t.abort_lateness_us);
  }

  // Brings the carriage to rest at `x0` with stage_driver/move_to unless joint_states says it
  // is there already. The call runs aside so that a cancel can stop the stage meanwhile.
  void position_at(GoalHandle& gh, double x0) {
    double here = NAN;
    {
      std::lock_guard<std::mutex> lock(position_mutex_);
      if (have_position_) here = carriage_mm_;
    }
    if (std::isfinite(here) && std::fabs(here - x0) <= position_tolerance_) return;
    feedback(gh, "positioning", 0.02);
    const std::string where = std::isfinite(here) ? number(here) + " mm" : std::string("unknown (no joint_states)");
    if (!move_client_.waitForExistence(ros::Duration(plan_timeout_)))
      throw CaptureFailed("positioning: the carriage is at " + where + ", the capture starts at x0 " +
                          number(x0) + " mm, and service " + move_client_.getService() +
                          " is not available within " + number(plan_timeout_) + " s");
    auto call = std::make_shared<MoveTo>();
    call->request.position = x0;
    call->request.speed = positioning_speed_;
    ros::ServiceClient client = move_client_;
    auto done = std::async(std::launch::async, [client, call]() mutable { return client.call(*call); });
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::duration<double>(positioning_timeout_);
    while (done.wait_for(std::chrono::milliseconds(20)) != std::future_status::ready) {
      if (stopping() || std::chrono::steady_clock::now() > deadline) {
        stop_stage();  // returns when the carriage is at rest
        done.wait();
        check_cancel("positioning");
        throw CaptureFailed("positioning: the move to x0 " + number(x0) + " mm did not end within " +
                            number(positioning_timeout_) + " s; the stage was stopped");
      }
    }
    if (!done.get())
      throw CaptureFailed("positioning: the call to " + move_client_.getService() + " failed");
    if (!call->response.success)
      throw CaptureFailed("positioning to x0 " + number(x0) + " mm from " + where + ": " +
                          call->response.message);
    {
      std::lock_guard<std::mutex> lock(position_mutex_);
      carriage_mm_ = call->response.final_position;
      have_position_ = true;
    }
  }

  void publish_restored(image_transport::Publisher& pub, const std_msgs::Header& header,
                        const cv::Mat& image) {
    pub.publish(cv_bridge::CvImage(header, sensor_msgs::image_encodings::TYPE_32FC1, image).toImageMsg());
  }

  void stop_stage() {
    if (stage_ && !stage_->getState().isDone()) stage_->cancelGoal();
    std_srvs::Trigger stop;
    if (stop_client_.exists()) stop_client_.call(stop);
  }

  double plan_timeout_ = 5, move_timeout_margin_ = 10, image_timeout_ = 10, psf_timeout_ = 10;
  double stamp_tolerance_ = 0.005;
  int default_iterations_ = 30;
  std::string default_boundary_ = "symmetric";
  int threads_ = 0;
  double positioning_speed_ = 0, positioning_timeout_ = 30, position_tolerance_ = 0.001;
  std::string joint_name_ = "carriage";
  int lateness_retries_ = 1;
  std::mutex position_mutex_;
  double carriage_mm_ = NAN;
  bool have_position_ = false;
  ros::Subscriber joint_sub_;
  ros::ServiceClient move_client_;

  Inbox<sensor_msgs::Image> images_, latents_;
  Inbox<PSF> psfs_;
  image_transport::Subscriber image_sub_, latent_sub_;
  ros::Subscriber psf_sub_;
  ros::ServiceClient plan_client_, stop_client_;
  std::unique_ptr<StageClient> stage_;
  image_transport::Publisher restored_pub_, restored_expected_pub_;
  ros::Publisher report_pub_;
  std::unique_ptr<Server> server_;

  std::mutex goal_mutex_;
  GoalHandle current_;
  bool busy_ = false;
  std::atomic<bool> cancel_requested_{false};
  std::atomic<bool> shutting_down_{false};
  std::thread worker_;
};

}  // namespace erfinv_stage

PLUGINLIB_EXPORT_CLASS(erfinv_stage::CaptureCoordinatorNodelet, nodelet::Nodelet)
