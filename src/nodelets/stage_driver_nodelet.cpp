// erfinv_stage/StageDriverNodelet: executes planned moves on a STEP/DIR drive (mock STR4,
// libgpiod lines, or a LinuxCNC HAL stepgen fed one sample per servo tick: backend hal),
// fires the camera trigger on the same clock, and reports.
// It translates: jobs, checks, stop and bookkeeping are timing/ (stage_driver.hpp, capture_job,
// positioning_job, executed_motion, driver_status). Private (~) interface (README, nodelet table):
//   action  ~execute         erfinv_stage/ExecuteTrajectory: a CaptureJob. A goal is REJECTED
//                            (nothing moves) when one is running, the drive is disabled, or the
//                            trajectory is bad (CaptureJob::make lists the checks). actionlib's
//                            SimpleActionServer cannot reject a goal (a new goal preempts the
//                            running one), so this is the plain actionlib::ActionServer.
//                            Feedback: progress (edge fraction) and t (plan time). Cancel: stop
//                            ramp, goal CANCELED.
//   service ~move_to         erfinv_stage/MoveTo, on a thread of its own: ros/move_to_server.hpp
//   ~stop, ~disable, ~enable, ~reset, ~assert_position, ~heartbeat: ros/stage_safety.hpp, on a
//                            thread of their own: ~stop and ~disable interrupt any move.
//   ~mock/estop              std_msgs/Bool, estop/source mock: the simulated e-stop button
//   Every move is refused while the e-stop is latched or the position is unknown.
//   joint_states, tf         ros/stage_state_publisher.hpp
//   ~commanded               StageTrajectory: the goal's plan, header.stamp = ROS time of t = 0
//   ~exposure                ExposureEvent: actual trigger edges, same clock mapping
//   ~executed, ~executed_path  StageTrajectory KIND_EXECUTED: the motor count at each actual STEP
//                            edge (every backend), and its nav_msgs/Path
//   ~lateness                EdgeLateness: per-edge lateness of each capture on plan time
//                            (at most ~lateness_max_points), its statistics and the abort bound
//   ~psf                     PSF SOURCE_EXECUTED of ~executed over the actual trigger window; the
//                            result carries it with its L1 to the plan's (~psf/max_l1 flags it)
//   ~ground_truth            mock only: the simulated carriage (what the mock camera renders)
//   Mid-move (mock, gpiod; ros/capture_stream.hpp): ~exposure, ~psf, ~exposed_executed and, mock
//   only, ~exposed_ground_truth, ~ground_truth_slice.
// Mock faults (mock/*) are read again at every goal (rosparam set between captures).
//   /diagnostics             backend, homing, timing statistics, drive-rule violations, faults
// Time: CLOCK_MONOTONIC is mapped to ROS time once at the start of each execution; every stamp
// of that execution uses the mapping. Parameters: config/stage.yaml (limits, frames, axis
// direction) + config/mock_stage.yaml or config/str4_stage.yaml, all in ~ (stage_driver_params.hpp).
#include <actionlib/server/action_server.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>

#include <memory>
#include <mutex>

#include "erfinv_stage/ros/capture_outcome.hpp"
#include "erfinv_stage/ros/capture_stream.hpp"
#include "erfinv_stage/ros/conversions.hpp"
#include "erfinv_stage/ros/move_to_server.hpp"
#include "erfinv_stage/ros/ros_time.hpp"
#include "erfinv_stage/ros/stage_driver_params.hpp"
#include "erfinv_stage/ros/stage_safety.hpp"
#include "erfinv_stage/ros/stage_state_publisher.hpp"
#include "erfinv_stage/timing/capture_job.hpp"
#include "erfinv_stage/timing/driver_status.hpp"
#include "erfinv_stage/timing/executed_motion.hpp"

namespace erfinv_stage {

class StageDriverNodelet : public nodelet::Nodelet {
 public:
  ~StageDriverNodelet() override {
    if (driver_) driver_->stop("driver shutting down");  // a move_to waiting for rest returns
    move_to_.reset();
    safety_.reset();
    state_.reset();
    driver_.reset();  // stops a move and joins the worker, which may still report to the server
    hal_.reset();
    server_.reset();
  }

 private:
  using Server = actionlib::ActionServer<ExecuteTrajectoryAction>;
  using GoalHandle = Server::GoalHandle;

  // One goal's ROS side: its handle, its job, and the ROS time of its plan time 0 (at start).
  struct Capture {
    GoalHandle gh;
    std::shared_ptr<const CaptureJob> job;
    ros::Time t_zero;
    PlanClock clock;
    std::unique_ptr<CaptureStream> stream;  // what goes out mid-move (the driver's worker only)
  };

  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    try {
      p_ = load_stage_driver_params(pnh);
      clock_ = std::make_unique<MonotonicClock>(static_cast<std::int64_t>(p_.spin_us * 1e3));
      backend_ = make_drive_backend(p_);
      mock_ = dynamic_cast<MockDrive*>(backend_.get());
      const auto warn = [this](const std::string& w) { NODELET_WARN_STREAM(w); };
      const StepGrid home = p_.setup.drive.grid(p_.home_position);
      if (backend_) {
        driver_ = std::make_unique<StageDriver>(*backend_, *clock_, p_.executor, home, p_.driver, warn);
      } else {  // hal: the stream into LinuxCNC HAL
        hal_ = connect_hal();
        driver_ = std::make_unique<StageDriver>(*hal_, *clock_, home, p_.driver, warn);
      }
      if (p_.enable_on_start) driver_->set_enabled(true);
      std::function<bool()> hal_estop;
      if (hal_) hal_estop = [hal = hal_.get()] { return hal->estop_pin(); };
      safety_ = std::make_unique<StageSafety>(pnh, *driver_, p_.setup.limits.travel_min,
                                              p_.setup.limits.travel_max, p_.estop,
                                              [this](const std::string& w) { NODELET_WARN_STREAM(w); },
                                              std::move(hal_estop));
    } catch (const std::exception& e) {
      NODELET_FATAL_STREAM("stage driver cannot start: " << e.what());
      throw;
    }
    commanded_pub_ = pnh.advertise<StageTrajectory>("commanded", 2, true);
    exposure_pub_ = pnh.advertise<ExposureEvent>("exposure", 10);
    executed_pub_ = pnh.advertise<StageTrajectory>("executed", 2, true);
    executed_path_pub_ = pnh.advertise<nav_msgs::Path>("executed_path", 2, true);
    lateness_pub_ = pnh.advertise<EdgeLateness>("lateness", 2, true);
    psf_pub_ = pnh.advertise<PSF>("psf", 2, true);
    if (mock_) ground_truth_pub_ = pnh.advertise<StageTrajectory>("ground_truth", 2, true);
    stream_topics_ = std::make_unique<CaptureStreamTopics>(pnh, mock_ != nullptr);
    state_ = std::make_unique<StageStatePublisher>(nh, *driver_, p_);

    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    updater_->setHardwareID("STR4 (" + driver_->executor().name() + ")");
    updater_->add("stage driver", this, &StageDriverNodelet::diagnose);
    diag_timer_ = nh.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) { updater_->update(); });

    move_to_ = std::make_unique<MoveToServer>(pnh, *driver_, p_, [this](const std::string& m) { NODELET_INFO_STREAM(m); },
                                              [this](const std::string& w) { NODELET_WARN_STREAM(w); });
    server_ = std::make_unique<Server>(pnh, "execute", [this](GoalHandle gh) { on_goal(gh); },
                                       [this](GoalHandle gh) { on_cancel(gh); }, false);
    server_->start();
    const DriveConfig& d = p_.setup.drive;
    NODELET_INFO_STREAM("stage driver ready: backend " << driver_->executor().name() << ", " << d.steps_per_mm
                        << " steps/mm, max " << d.max_speed() << " mm/s, home " << p_.home_position
                        << " mm, travel [" << p_.setup.limits.travel_min << ", "
                        << p_.setup.limits.travel_max << "] mm, position "
                        << (driver_->position_known() ? "known (home)" : "UNKNOWN: ~assert_position first")
                        << (safety_->has_estop_input() ? ", e-stop input wired" : ""));
  }

  // HAL may still be coming up (hal_stage.launch starts both at once): retry until
  // ~hal/connect_timeout, then fail with the last reason.
  std::unique_ptr<HalServoExecutor> connect_hal() {
    const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(p_.hal_connect_timeout);
    for (;;) {
      try {
        return std::make_unique<HalServoExecutor>(*clock_, p_.hal);
      } catch (const BackendError& e) {
        if (ros::WallTime::now() > until) throw;
        NODELET_INFO_STREAM_THROTTLE(2.0, "waiting for HAL: " << e.what());
        ros::WallDuration(0.25).sleep();
      }
    }
  }

  // ---------------------------------------------------------------- action
  // on_goal and on_cancel run under actionlib's lock; the driver's worker reports outside it.
  void on_goal(GoalHandle gh) {
    auto c = std::make_shared<Capture>();
    c->gh = gh;
    const StageTrajectory& msg = gh.getGoal()->trajectory;
    StageDriver::Callbacks cb;
    cb.accepted = [c](StageDriver::Ticket) { c->gh.setAccepted("executing " + c->job->id()); };
    cb.started = [this, c](const PlanClock& clock) { on_started(*c, clock); };
    cb.progress = [this, c](const ExecutorProgress& pr) { on_progress(*c, pr); };
    cb.done = [this, c](const JobReport& r) { on_capture_done(*c, r); };
    StageDriver::Submission sub;
    try {
      validate_trajectory_msg(msg);
      if (mock_ && !driver_->busy()) mock_->set_faults(load_mock_faults(getPrivateNodeHandle()));
      sub = driver_->submit([&](const CarriagePosition& carriage) {
        return c->job = CaptureJob::make(msg.trajectory_id, samples_from_msg(msg), plan_from_msg(msg),
                                         p_.setup, carriage);
      }, cb);
    } catch (const std::exception& e) {
      return reject(gh, std::string("bad trajectory: ") + e.what());
    }
    if (sub.refused != StageDriver::Refusal::kNone) return reject(gh, driver_->describe(sub.refused));
    std::lock_guard<std::mutex> lock(goal_mutex_);
    active_goal_ = gh;
    active_ticket_ = sub.ticket;
  }

  void reject(GoalHandle& gh, const std::string& why) {
    ExecuteTrajectoryResult res;
    res.success = false;
    res.message = why;
    res.final_position = driver_->position();
    NODELET_WARN_STREAM("execute goal rejected: " << why);
    gh.setRejected(res, why);
  }

  void on_cancel(GoalHandle gh) {
    std::lock_guard<std::mutex> lock(goal_mutex_);
    if (active_ticket_ && gh == active_goal_) driver_->cancel(active_ticket_, "goal canceled");
  }

  // The one clock mapping of this execution: CLOCK_MONOTONIC -> ROS time, taken now.
  void on_started(Capture& c, const PlanClock& clock) {
    const ros::Time now = ros::Time::now();
    c.t_zero = ros_time_at(now, static_cast<double>(clock.start_ns - clock_->now_ns()) * 1e-9 - clock.t_begin,
                           "plan start t0");
    c.clock = clock;
    StageTrajectory commanded = c.gh.getGoal()->trajectory;
    commanded.header.stamp = c.t_zero;
    if (commanded.header.frame_id.empty()) commanded.header.frame_id = p_.stage.frames.stage_base;
    commanded_pub_.publish(commanded);
    c.stream = std::make_unique<CaptureStream>(c.job, c.gh.getGoal()->trajectory, p_, clock, c.t_zero,
                                               latency(), mock_ != nullptr);
  }

  double latency() const { return mock_ ? mock_->config().faults.trigger_latency : 0.0; }

  // Feedback at feedback_period; the mid-move messages at every progress report.
  void on_progress(Capture& c, const ExecutorProgress& pr) {
    if (!c.stream) return;  // on_started failed: nothing to map time with
    if (c.stream->feedback_due()) c.gh.publishFeedback(to_msg(pr));
    const CaptureStreamMessages m = c.stream->poll(
        pr, driver_->executor(), [this](const StageTrajectory& s) { stream_topics_->publish_slice(s); });
    if (!m.warning.empty()) NODELET_WARN_STREAM(m.warning);
    stream_topics_->publish(m, psf_pub_, exposure_pub_);
  }

  void on_capture_done(Capture& c, const JobReport& rep) {
    const StageTrajectory& goal = c.gh.getGoal()->trajectory;
    const CaptureOutcome out = capture_outcome(*c.job, rep, goal, p_, c.t_zero, latency());
    const ExecuteTrajectoryResult& res = out.result;
    const bool early_exposure = c.stream && c.stream->exposure_sent();
    const bool early_psf = c.stream && c.stream->psf_sent();
    // The camera's inputs first (last slice, ground truth, then the exposure that completes its
    // pair). An exposure sent early whose move then ended void gets no ground truth: no stream.
    if (out.ground_truth && (out.exposed || !early_exposure)) {
      if (c.stream) NODELET_INFO_STREAM("'" << c.job->id() << "': " << stream_topics_->publish_last_slice(*c.stream, driver_->executor()));
      ground_truth_pub_.publish(*out.ground_truth);
    }
    executed_pub_.publish(res.executed);
    lateness_pub_.publish(to_lateness_msg(rep, res.executed, p_.lateness_max_points, p_.executor.abort_lateness_us));
    if (res.psf.kernel.empty())
      NODELET_WARN_STREAM("no executed PSF for '" << goal.trajectory_id << "': " << out.psf_error);
    else if (!early_psf) psf_pub_.publish(res.psf);
    if (out.exposed && !early_exposure) exposure_pub_.publish(res.exposure);
    {
      std::lock_guard<std::mutex> lock(goal_mutex_);
      last_psf_l1_ = res.psf_l1_executed_vs_planned;
      last_psf_l1_exceeded_ = res.psf_l1_exceeded;
    }
    if (res.psf_l1_exceeded)
      NODELET_WARN_STREAM("'" << goal.trajectory_id << "': executed PSF differs from the plan's by L1 "
                          << res.psf_l1_executed_vs_planned << " > psf/max_l1 " << p_.psf.max_l1);
    try {
      executed_path_pub_.publish(to_path(res.executed.t, res.executed.x, p_.stage.frames.stage_base, c.t_zero));
    } catch (const std::exception& e) {
      NODELET_WARN_STREAM("executed path not published: " << e.what());
    }
    NODELET_INFO_STREAM(res.message << "; executed PSF L1 vs planned " << res.psf_l1_executed_vs_planned);
    if (rep.canceled) c.gh.setCanceled(res, res.message);
    else if (res.success) c.gh.setSucceeded(res, res.message);
    else c.gh.setAborted(res, res.message);
  }

  // ---------------------------------------------------------------- diagnostics
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& st) {
    const DriverStatus s = driver_status(*driver_, p_.setup.drive, mock_);
    for (const auto& [key, value] : s.values) st.add(key, value);
    std::lock_guard<std::mutex> lock(goal_mutex_);
    st.add("executed PSF L1 vs planned (last capture)", last_psf_l1_);
    st.add("executed PSF L1 bound (psf/max_l1)", p_.psf.max_l1);
    if (last_psf_l1_exceeded_ && s.level == DriverStatus::Level::kOk)
      return st.summary(1, "last capture's executed PSF strays from the plan (L1 " + number(last_psf_l1_) + ")");
    st.summary(static_cast<int>(s.level), s.summary);  // OK, WARN, ERROR are 0, 1, 2 in both
  }

  // ---------------------------------------------------------------- members
  StageDriverParams p_;
  std::unique_ptr<Clock> clock_;
  std::unique_ptr<DriveBackend> backend_;
  MockDrive* mock_ = nullptr;
  std::unique_ptr<HalServoExecutor> hal_;  // backend hal (then backend_ is null)
  std::unique_ptr<StageDriver> driver_;

  std::mutex goal_mutex_;  // the goal that cancel may stop
  GoalHandle active_goal_;
  StageDriver::Ticket active_ticket_ = 0;
  double last_psf_l1_ = 0;
  bool last_psf_l1_exceeded_ = false;

  ros::Publisher commanded_pub_, exposure_pub_, executed_pub_, executed_path_pub_, lateness_pub_;
  ros::Publisher psf_pub_, ground_truth_pub_;
  std::unique_ptr<CaptureStreamTopics> stream_topics_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::Timer diag_timer_;
  std::unique_ptr<StageSafety> safety_;
  std::unique_ptr<StageStatePublisher> state_;
  std::unique_ptr<MoveToServer> move_to_;
  std::unique_ptr<Server> server_;
};

}  // namespace erfinv_stage

PLUGINLIB_EXPORT_CLASS(erfinv_stage::StageDriverNodelet, nodelet::Nodelet)
