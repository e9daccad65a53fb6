// erfinv_stage/StageDriverNodelet: executes planned moves on a STEP/DIR drive (mock STR4 or
// libgpiod lines) with hard timing, fires the camera trigger on the same clock, and reports.
//
// Private (~) interface, see the README's nodelet table:
//   action  ~execute         erfinv_stage/ExecuteTrajectory. A goal is REJECTED (nothing moves)
//                            when one is running, the drive is disabled, or the trajectory is bad:
//                            non-monotonic t, NaN, samples beyond the soft travel, a plan that
//                            plan_capture cannot rebuild from the message's spec + limits or that
//                            disagrees with the samples, beyond the stage's v_max/a_max, not
//                            starting at the carriage's position, or too fast for the drive
//                            (validate_step_schedule). actionlib's SimpleActionServer cannot
//                            reject a goal (a new goal preempts the running one), so this is the
//                            plain actionlib::ActionServer. Cancel: stop ramp, goal CANCELED.
//   service ~move_to         erfinv_stage/MoveTo: a positioning move, rest to rest at `position`
//                            (plan_positioning_move at ~positioning_speed / ~positioning_accel,
//                            no trigger), through the same step schedule, validation and executor
//                            as ~execute; refused (nothing moves) while a move runs, when
//                            disabled, or off the travel. Returns when the carriage is at rest;
//                            ~stop ends it early (success false). roscpp serves one call of a
//                            service at a time: a second move_to waits for the first to end.
//   service ~stop            std_srvs/Trigger: stop ramp now (returns when at rest)
//   service ~enable/~disable std_srvs/Trigger: the ENABLE line (disable refused while moving)
//   joint_states (public)    sensor_msgs/JointState, joint ~joint_name, at ~joint_state_rate
//   tf                       stage_base -> carriage (dynamic, same rate), carriage -> camera (static)
//   ~commanded               StageTrajectory: the goal's plan, header.stamp = ROS time of t = 0
//   ~exposure                ExposureEvent: actual trigger edges, same clock mapping
//   ~executed, ~executed_path  StageTrajectory KIND_EXECUTED (mock: ground truth; gpiod: the
//                            commanded steps at their actual edge times) and its nav_msgs/Path
//   /diagnostics             backend, homing, timing statistics, drive-rule violations, faults
// Time: CLOCK_MONOTONIC is mapped to ROS time once at the start of each execution; every stamp
// of that execution uses the mapping. Parameters: config/stage.yaml (limits, frames, axis
// direction) + config/mock_stage.yaml or config/str4_stage.yaml, all in ~; checked at start-up.
#include "erfinv_stage/ros/conversions.hpp"

#include <actionlib/server/action_server.h>
#include <erfinv_stage/MoveTo.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/TransformStamped.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_srvs/Trigger.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "erfinv_stage/timing/clock.hpp"
#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/timing/gpiod_drive.hpp"
#include "erfinv_stage/timing/mock_drive.hpp"
#include "erfinv_stage/core/positioning_move.hpp"
#include "erfinv_stage/ros/params.hpp"
#include "erfinv_stage/timing/schedule_validation.hpp"
#include "erfinv_stage/timing/step_executor.hpp"
#include "erfinv_stage/timing/step_schedule.hpp"

namespace erfinv_stage {

class StageDriverNodelet : public nodelet::Nodelet {
 public:
  ~StageDriverNodelet() override {
    if (executor_ && executor_->busy()) executor_->request_stop("driver shutting down");
    {
      std::lock_guard<std::mutex> lock(goal_mutex_);
      quit_ = true;
    }
    job_cv_.notify_all();
    if (worker_.joinable()) worker_.join();
    if (server_) server_.reset();
  }

 private:
  using Server = actionlib::ActionServer<ExecuteTrajectoryAction>;
  using GoalHandle = Server::GoalHandle;

  // A goal turned into something the executor can play.
  struct Prepared {
    StageTrajectory msg;
    CapturePlan plan;
    StepSchedule schedule;
  };

  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    try {
      load_parameters(pnh);
      make_backend();
    } catch (const std::exception& e) {
      NODELET_FATAL_STREAM("stage driver cannot start: " << e.what());
      throw;
    }
    executor_ = std::make_unique<StepExecutor>(*backend_, *clock_, exec_cfg_);
    count_ = 0;  // homed: the carriage is at home_position (count 0 of the step grid)
    if (enable_on_start_) set_enable(true);

    joint_pub_ = nh.advertise<sensor_msgs::JointState>("joint_states", 10);
    commanded_pub_ = pnh.advertise<StageTrajectory>("commanded", 2, true);
    exposure_pub_ = pnh.advertise<ExposureEvent>("exposure", 10);
    executed_pub_ = pnh.advertise<StageTrajectory>("executed", 2, true);
    executed_path_pub_ = pnh.advertise<nav_msgs::Path>("executed_path", 2, true);
    publish_static_camera();

    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    updater_->setHardwareID("STR4 (" + backend_->name() + ")");
    updater_->add("stage driver", this, &StageDriverNodelet::diagnose);
    diag_timer_ = nh.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) { updater_->update(); });
    joint_timer_ = nh.createTimer(ros::Duration(1.0 / joint_state_rate_),
                                  [this](const ros::TimerEvent&) { publish_joint_state(); });

    stop_srv_ = pnh.advertiseService("stop", &StageDriverNodelet::on_stop, this);
    move_to_srv_ = pnh.advertiseService("move_to", &StageDriverNodelet::on_move_to, this);
    enable_srv_ = pnh.advertiseService("enable", &StageDriverNodelet::on_enable, this);
    disable_srv_ = pnh.advertiseService("disable", &StageDriverNodelet::on_disable, this);
    server_ = std::make_unique<Server>(pnh, "execute", [this](GoalHandle gh) { on_goal(gh); },
                                       [this](GoalHandle gh) { on_cancel(gh); }, false);
    worker_ = std::thread([this] { work(); });
    server_->start();
    NODELET_INFO_STREAM("stage driver ready: backend " << backend_->name() << ", "
                        << drive_.steps_per_mm << " steps/mm, max " << drive_.max_speed()
                        << " mm/s, home " << home_position_ << " mm, travel ["
                        << stage_.limits.travel_min << ", " << stage_.limits.travel_max << "] mm");
  }

  // ---------------------------------------------------------------- parameters
  void load_parameters(const ros::NodeHandle& pnh) {
    stage_ = load_stage_config(pnh);
    backend_name_ = params::get_one_of(pnh, "backend", "mock", {"mock", "gpiod"});
    drive_.steps_per_mm = params::get_positive(pnh, "steps_per_mm", 160.0);
    drive_.direction_polarity = stage_.axis_direction;
    drive_.min_pulse_width = params::get_positive(pnh, "min_pulse_width_us", 2.5) * 1e-6;
    drive_.step_pulse_width = params::get_positive(pnh, "step_pulse_width_us", 5.0) * 1e-6;
    drive_.dir_setup = params::get_non_negative(pnh, "dir_setup_us", 5.0) * 1e-6;
    drive_.dir_hold = params::get_non_negative(pnh, "dir_hold_us", 5.0) * 1e-6;
    drive_.max_step_rate = params::get_positive(pnh, "max_step_rate", 20000.0);
    try {
      drive_.validate();
    } catch (const InvalidArgument& e) {
      throw InvalidArgument(pnh.resolveName("drive"), "", e.what());
    }
    exec_cfg_.realtime.enabled = params::get_bool(pnh, "realtime", true);
    exec_cfg_.realtime.priority = params::get_int_in_range(pnh, "realtime_priority", 80, 1, 99);
    exec_cfg_.realtime.lock_memory = params::get_bool(pnh, "lock_memory", true);
    spin_us_ = params::get_in_range(pnh, "spin_us", 0.0, 0.0, 10000.0);
    exec_cfg_.lateness_threshold_us = params::get_positive(pnh, "lateness_threshold_us", 100.0);
    exec_cfg_.abort_lateness_us = params::get_non_negative(pnh, "abort_lateness_us", 5000.0);
    exec_cfg_.stop_deceleration = params::get_non_negative(pnh, "stop_deceleration", 0.0);
    if (exec_cfg_.stop_deceleration == 0) exec_cfg_.stop_deceleration = stage_.limits.a_max;
    if (!(exec_cfg_.stop_deceleration > 0))
      throw InvalidArgument(pnh.resolveName("stop_deceleration"), "0",
                             "must be > 0 when the stage has no a_max (a stop needs a ramp)");
    lead_time_ = params::get_in_range(pnh, "lead_time", 0.05, 0.001, 5.0);
    positioning_speed_ = params::get_positive(pnh, "positioning_speed", 50.0);
    positioning_accel_ = params::get_positive(pnh, "positioning_accel", 500.0);
    if (stage_.limits.v_max > 0 && positioning_speed_ > stage_.limits.v_max)
      throw InvalidArgument(pnh.resolveName("positioning_speed"), number(positioning_speed_),
                             "must be <= the stage's v_max " + number(stage_.limits.v_max) + " mm/s");
    if (stage_.limits.a_max > 0 && positioning_accel_ > stage_.limits.a_max)
      throw InvalidArgument(pnh.resolveName("positioning_accel"), number(positioning_accel_),
                             "must be <= the stage's a_max " + number(stage_.limits.a_max) + " mm/s^2");
    trigger_.enabled = params::get_bool(pnh, "trigger_enabled", true);
    trigger_.mode = params::get_one_of(pnh, "trigger_mode", "width", {"width", "edge"}) == "width"
                        ? TriggerConfig::Mode::kWidth
                        : TriggerConfig::Mode::kEdge;
    trigger_.pulse_width = params::get_positive(pnh, "trigger_pulse_width", 0.001);
    home_position_ = params::get_double(pnh, "home_position", 0.0);
    if (std::isfinite(stage_.limits.travel_min) &&
        (home_position_ < stage_.limits.travel_min || home_position_ > stage_.limits.travel_max))
      throw InvalidArgument(pnh.resolveName("home_position"), number(home_position_),
                             "must be within the travel [" + number(stage_.limits.travel_min) +
                                 ", " + number(stage_.limits.travel_max) + "] mm");
    enable_on_start_ = params::get_bool(pnh, "enable_on_start", true);
    joint_state_rate_ = params::get_in_range(pnh, "joint_state_rate", 50.0, 1.0, 1000.0);
    joint_name_ = params::get_string(pnh, "joint_name", "carriage");
    executed_dt_ = params::get_in_range(pnh, "executed_sample_dt", 0.001, 1e-5, 0.1);
    sample_tolerance_ = params::get_in_range(pnh, "sample_tolerance", 1e-6, 1e-12, 1.0);
    camera_xyz_[0] = params::get_double(pnh, "camera_x", 0.0);
    camera_xyz_[1] = params::get_double(pnh, "camera_y", 0.0);
    camera_xyz_[2] = params::get_double(pnh, "camera_z", 0.05);
    camera_rpy_[0] = params::get_double(pnh, "camera_roll", 0.0);
    camera_rpy_[1] = params::get_double(pnh, "camera_pitch", 0.0);
    camera_rpy_[2] = params::get_double(pnh, "camera_yaw", 0.0);

    if (backend_name_ == "mock") {
      MockFaults& f = mock_cfg_.faults;
      f.torque_accel_limit = params::get_non_negative(pnh, "mock/torque_accel_limit", 0.0);
      f.lag = params::get_in_range(pnh, "mock/lag", 0.0, 0.0, 1.0);
      f.scale_error = params::get_in_range(pnh, "mock/scale_error", 0.0, -0.5, 0.5);
      f.trigger_latency = params::get_in_range(pnh, "mock/trigger_latency", 0.0, 0.0, 1.0);
      f.stall_after_steps = params::get_int_in_range(pnh, "mock/stall_after_steps", -1, -1, 1 << 30);
      f.disconnect_after_edges =
          params::get_int_in_range(pnh, "mock/disconnect_after_edges", -1, -1, 1 << 30);
      mock_cfg_.drive = drive_;
      mock_cfg_.home_position = home_position_;
    } else {
      gpiod_cfg_.chip = params::get_string(pnh, "gpiod/chip", "gpiochip0");
      gpiod_cfg_.consumer = params::get_string(pnh, "gpiod/consumer", "erfinv_stage");
      const char* names[kDriveLineCount] = {"step", "dir", "enable", "trigger"};
      const int defaults[kDriveLineCount] = {17, 27, 22, 23};
      for (int i = 0; i < kDriveLineCount; ++i) {
        gpiod_cfg_.lines[i].offset = params::get_int_in_range(
            pnh, std::string("gpiod/") + names[i] + "_offset", defaults[i], -1, 1023);
        gpiod_cfg_.lines[i].active_low =
            params::get_bool(pnh, std::string("gpiod/") + names[i] + "_active_low", false);
      }
    }
  }

  void make_backend() {
    clock_ = std::make_unique<MonotonicClock>(static_cast<std::int64_t>(spin_us_ * 1e3));
    if (backend_name_ == "mock") {
      auto mock = std::make_unique<MockDrive>(mock_cfg_);
      mock_ = mock.get();
      backend_ = std::move(mock);
    } else {
      backend_ = std::make_unique<GpiodDrive>(gpiod_cfg_);
    }
  }

  // ---------------------------------------------------------------- drive lines
  void set_enable(bool on) {
    backend_->write(DriveLine::kEnable, on, clock_->now_ns());
    enabled_ = on;
  }

  double position() const {  // commanded, mm
    if (executor_->busy()) return executor_->progress().position;
    return home_position_ + static_cast<double>(count_.load()) / drive_.steps_per_mm;
  }

  // ---------------------------------------------------------------- goal checks
  // Throws InvalidArgument with the reason; nothing has moved.
  Prepared prepare(const StageTrajectory& msg) const {
    Prepared p;
    p.msg = msg;
    const std::size_t n = msg.t.size();
    if (n < 2) throw InvalidArgument("trajectory samples", static_cast<double>(n), "must be >= 2");
    if (msg.x.size() != n)
      throw InvalidArgument("trajectory x size", static_cast<double>(msg.x.size()),
                            "must equal the size of t (" + std::to_string(n) + ")");
    for (const auto* arr : {&msg.v, &msg.a})
      if (!arr->empty() && arr->size() != n)
        throw InvalidArgument("trajectory v/a size", static_cast<double>(arr->size()),
                              "must be 0 or the size of t (" + std::to_string(n) + ")");
    for (std::size_t i = 0; i < n; ++i) {
      const std::string at = "[" + std::to_string(i) + "]";
      require_finite("trajectory t" + at, msg.t[i]);
      require_finite("trajectory x" + at, msg.x[i]);
      if (!msg.v.empty()) require_finite("trajectory v" + at, msg.v[i]);
      if (!msg.a.empty()) require_finite("trajectory a" + at, msg.a[i]);
      if (i > 0 && !(msg.t[i] > msg.t[i - 1]))
        throw InvalidArgument("trajectory t" + at, msg.t[i],
                              "times must increase strictly (t[" + std::to_string(i - 1) +
                                  "] = " + number(msg.t[i - 1]) + ")");
      require_in_range("trajectory x" + at + " (soft travel limit)", msg.x[i],
                       stage_.limits.travel_min, stage_.limits.travel_max);
    }
    // The driver flies the exact analytic plan, rebuilt from the spec + limits the message was
    // planned from, and only if it is the plan the samples show.
    p.plan = plan_from_msg(msg);
    if (!p.plan.executable)
      throw InvalidArgument("trajectory spec paper_timing", 1,
                            "is not executable (it starts and ends at speed v_e)");
    const double dt_tol = 1e-9 * (1 + std::fabs(p.plan.t_final));
    if (msg.t.front() < p.plan.move.t_begin() - dt_tol || msg.t.back() > p.plan.move.t_end() + dt_tol)
      throw InvalidArgument("trajectory time span end", msg.t.back(),
                            "must lie within the rebuilt plan's [" + number(p.plan.move.t_begin()) +
                                ", " + number(p.plan.move.t_end()) + "] s");
    for (std::size_t i = 0; i < n; ++i) {
      const double x = p.plan.move.state(msg.t[i]).x;
      if (std::fabs(x - msg.x[i]) > sample_tolerance_)
        throw InvalidArgument("trajectory x[" + std::to_string(i) + "]", msg.x[i],
                              "disagrees with the plan rebuilt from its spec (" + number(x) +
                                  " mm at t = " + number(msg.t[i]) + " s; tolerance " +
                                  number(sample_tolerance_) + " mm)");
    }
    // The stage's own limits, whatever the message's limits said.
    const StageLimits& L = stage_.limits;
    const double x0 = p.plan.move.state(p.plan.move.t_begin()).x;
    const double xf = p.plan.move.state(p.plan.move.t_end()).x;
    require_in_range("plan start x0 (soft travel limit)", x0, L.travel_min, L.travel_max);
    require_in_range("plan end xf (soft travel limit)", xf, L.travel_min, L.travel_max);
    if (L.v_max > 0) require_at_most("plan peak speed (stage v_max)", p.plan.peak_speed, L.v_max * (1 + 1e-9));
    if (L.a_max > 0) require_at_most("plan peak acceleration (stage a_max)", p.plan.peak_accel, L.a_max * (1 + 1e-9));
    const double here = position();
    if (std::fabs(x0 - here) > 0.5 / drive_.steps_per_mm)
      throw InvalidArgument("plan start x0", x0,
                            "must be the carriage's position " + number(here) + " mm (within half a step)",
                            here);
    p.schedule = build_step_schedule(p.plan.move, drive_, home_position_, count_.load(),
                                     ExposureWindow{p.plan.exposure_start, p.plan.exposure_end},
                                     trigger_);
    validate_step_schedule(p.schedule);  // too fast for the drive: names step, time, max speed
    return p;
  }

  // ---------------------------------------------------------------- action
  void on_goal(GoalHandle gh) {
    ExecuteTrajectoryResult res;
    const auto reject = [&](const std::string& why) {
      res.success = false;
      res.message = why;
      res.final_position = position();
      NODELET_WARN_STREAM("execute goal rejected: " << why);
      gh.setRejected(res, why);
    };
    std::lock_guard<std::mutex> lock(goal_mutex_);
    if (busy_) return reject("busy: executing '" + active_id_ + "'; cancel it or wait");
    if (!enabled_) return reject("the drive is disabled; call ~enable first");
    Prepared p;
    try {
      p = prepare(gh.getGoal()->trajectory);
    } catch (const std::exception& e) {
      return reject(std::string("bad trajectory: ") + e.what());
    }
    busy_ = true;
    cancel_requested_ = false;
    active_id_ = p.msg.trajectory_id;
    active_goal_ = std::make_unique<GoalHandle>(gh);
    gh.setAccepted("executing " + active_id_);
    job_ = std::make_unique<Job>(Job{gh, std::move(p)});
    job_cv_.notify_all();
  }

  // The execution worker. Lock order: actionlib's own lock (held around on_goal / on_cancel),
  // then goal_mutex_. So this thread never calls into actionlib while holding goal_mutex_.
  void work() {
    for (;;) {
      std::unique_ptr<Job> job;
      {
        std::unique_lock<std::mutex> lock(goal_mutex_);
        job_cv_.wait(lock, [this] { return job_ || quit_; });
        if (quit_) return;
        job = std::move(job_);
      }
      execute(job->gh, std::move(job->prepared));
    }
  }

  void on_cancel(GoalHandle gh) {
    std::lock_guard<std::mutex> lock(goal_mutex_);
    if (busy_ && active_goal_ && gh == *active_goal_) {
      cancel_requested_ = true;
      executor_->request_stop("goal canceled");
    }
  }

  // One execution, on its own thread (the executor plays on a further real-time thread).
  void execute(std::optional<GoalHandle> gh, Prepared p) {
    const bool positioning = !gh;  // no trigger, no capture topics; the service waits for it
    const StepSchedule& s = p.schedule;
    if (mock_) mock_->clear_history();
    // The one clock mapping of this execution: CLOCK_MONOTONIC -> ROS time.
    const std::int64_t mono0 = MonotonicClock::monotonic_now_ns();
    const ros::Time ros0 = ros::Time::now();
    const std::int64_t start_ns = mono0 + static_cast<std::int64_t>(lead_time_ * 1e9);
    const auto stamp_of = [&](std::int64_t mono) { return ros0 + ros::Duration(static_cast<double>(mono - mono0) * 1e-9); };
    // ROS time of plan time 0 (t = 0 of the samples).
    const ros::Time t_zero = stamp_of(start_ns) - ros::Duration(s.t_begin);

    StageTrajectory commanded = p.msg;
    commanded.header.stamp = t_zero;
    if (commanded.header.frame_id.empty()) commanded.header.frame_id = stage_.frames.stage_base;
    if (!positioning) commanded_pub_.publish(commanded);

    ExecutionResult r;
    std::string error;
    try {
      executor_->start(s, start_ns);
      if (cancel_requested_) executor_->request_stop("goal canceled");
      while (executor_->busy()) {
        const ExecutorProgress pr = executor_->progress();
        ExecuteTrajectoryFeedback fb;
        fb.progress = pr.fraction;
        fb.position = pr.position;
        fb.lateness_us = pr.lateness_us;
        if (gh) gh->publishFeedback(fb);
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
      r = executor_->wait();
    } catch (const std::exception& e) {
      error = e.what();
      r = ExecutionResult{};
      r.final_count = count_.load();
    }
    count_ = r.final_count;

    ExecuteTrajectoryResult res;
    res.final_position = home_position_ + static_cast<double>(r.final_count) / drive_.steps_per_mm;
    res.timing = to_timing_msg(r);
    res.faults = backend_->faults();
    if (!r.reason.empty()) res.faults.insert(res.faults.begin(), r.reason);
    if (!error.empty()) res.faults.insert(res.faults.begin(), error);
    res.drive_rule_violations = static_cast<uint32_t>(backend_->rule_violations());
    if (!positioning) res.executed = executed_msg(p, r, t_zero, stamp_of);
    if (!positioning && r.trigger_rise_ns >= 0) {
      ExposureEvent ev;
      ev.header.stamp = stamp_of(r.trigger_rise_ns);
      ev.header.frame_id = stage_.frames.camera;
      ev.trajectory_id = p.msg.trajectory_id;
      ev.start = stamp_of(r.trigger_rise_ns);
      ev.end = stamp_of(r.trigger_fall_ns >= 0 ? r.trigger_fall_ns : r.trigger_rise_ns);
      ev.mid = ev.start + ros::Duration((ev.end - ev.start).toSec() / 2);
      ev.x_start = r.trigger_rise_x;
      ev.x_end = r.trigger_fall_x;
      res.exposure = ev;
      if (r.valid) exposure_pub_.publish(ev);  // an aborted exposure is void
    }
    if (!positioning) {
      executed_pub_.publish(res.executed);
      try {
        executed_path_pub_.publish(to_path(res.executed.t, res.executed.x, stage_.frames.stage_base, t_zero));
      } catch (const std::exception& e) {
        NODELET_WARN_STREAM("executed path not published: " << e.what());
      }
    }
    {
      std::lock_guard<std::mutex> lock(diag_mutex_);
      last_result_ = r;
      last_faults_ = res.faults;
      have_result_ = true;
    }
    res.success = r.valid && res.drive_rule_violations == 0 && error.empty() &&
                  (!positioning || r.ramp_steps == 0);  // a stopped positioning move did not arrive
    std::ostringstream msg;
    msg << (res.success ? "executed " : "failed ") << p.msg.trajectory_id << ": " << r.steps_played
        << " steps (+" << r.ramp_steps << " stop-ramp), final " << res.final_position << " mm, lateness p50 "
        << r.stats.p50_us << " p99 " << r.stats.p99_us << " max " << r.stats.max_us << " us";
    if (!res.faults.empty()) msg << "; " << res.faults.front();
    res.message = msg.str();
    NODELET_INFO_STREAM(res.message);

    bool canceled;
    {
      std::lock_guard<std::mutex> lock(goal_mutex_);
      canceled = cancel_requested_;
      active_goal_.reset();
      busy_ = false;
      if (positioning) {
        positioning_result_ = res;
        positioning_done_ = true;
      }
    }
    idle_cv_.notify_all();
    if (!gh) return;
    if (canceled) gh->setCanceled(res, res.message);
    else if (res.success) gh->setSucceeded(res, res.message);
    else gh->setAborted(res, res.message);
  }

  static TimingStats to_timing_msg(const ExecutionResult& r) {
    TimingStats t;
    t.edges = static_cast<uint32_t>(r.stats.edges);
    t.p50_us = r.stats.p50_us;
    t.p99_us = r.stats.p99_us;
    t.max_us = r.stats.max_us;
    t.threshold_us = r.stats.threshold_us;
    t.over_threshold = static_cast<uint32_t>(r.stats.over_threshold);
    t.realtime = r.realtime.realtime();
    return t;
  }

  // Dense samples of what was executed: the mock's ground truth, else the commanded steps at
  // their actual edge times; joined linearly, every executed_sample_dt.
  template <typename StampOf>
  StageTrajectory executed_msg(const Prepared& p, const ExecutionResult& r, const ros::Time& t_zero,
                               const StampOf& stamp_of) const {
    std::vector<MotionSample> motion;
    if (!backend_->ground_truth(&motion) || motion.empty()) {
      motion.clear();
      motion.push_back({r.start_ns, p.schedule.position_begin()});
      std::int64_t count = p.schedule.count_begin;
      for (const EdgeRecord& e : r.edges) {
        if (e.line != DriveLine::kStep || !e.active) continue;
        count = e.step >= 0 ? p.schedule.count[e.step] : count;  // ramp steps: follow the result
        motion.push_back({e.actual_ns, home_position_ + static_cast<double>(count) / drive_.steps_per_mm});
      }
      if (r.ramp_steps > 0) motion.back().x = home_position_ + static_cast<double>(r.final_count) / drive_.steps_per_mm;
    }
    StageTrajectory out;
    out.header.stamp = t_zero;
    out.header.frame_id = stage_.frames.stage_base;
    out.trajectory_id = p.msg.trajectory_id;
    out.kind = StageTrajectory::KIND_EXECUTED;
    out.spec = p.msg.spec;
    out.limits = p.msg.limits;
    const auto plan_time = [&](std::int64_t mono) { return (stamp_of(mono) - t_zero).toSec(); };
    const double t_first = plan_time(motion.front().t_ns);
    const double t_last = std::max(plan_time(motion.back().t_ns), p.plan.move.t_end());
    std::size_t j = 0;
    const std::size_t n_dt = static_cast<std::size_t>(std::floor((t_last - t_first) / executed_dt_));
    for (std::size_t i = 0; i <= n_dt + 1; ++i) {
      // Every executed_sample_dt, and the end (where the carriage came to rest) exactly once.
      const double t = std::min(t_first + static_cast<double>(i) * executed_dt_, t_last);
      if (!out.t.empty() && t <= out.t.back()) break;
      while (j + 1 < motion.size() && plan_time(motion[j + 1].t_ns) <= t) ++j;
      double x = motion[j].x;
      if (j + 1 < motion.size()) {
        const double ta = plan_time(motion[j].t_ns), tb = plan_time(motion[j + 1].t_ns);
        if (tb > ta) x += (motion[j + 1].x - motion[j].x) * std::clamp((t - ta) / (tb - ta), 0.0, 1.0);
      }
      out.t.push_back(t);
      out.x.push_back(x);
    }
    const std::size_t n = out.t.size();
    out.v.assign(n, 0.0);
    out.a.assign(n, 0.0);
    for (std::size_t i = 1; i + 1 < n; ++i) out.v[i] = (out.x[i + 1] - out.x[i - 1]) / (out.t[i + 1] - out.t[i - 1]);
    for (std::size_t i = 1; i + 1 < n; ++i) out.a[i] = (out.v[i + 1] - out.v[i - 1]) / (out.t[i + 1] - out.t[i - 1]);
    if (r.trigger_rise_ns >= 0) {
      out.exposure_start = plan_time(r.trigger_rise_ns);
      out.exposure_end = plan_time(r.trigger_fall_ns >= 0 ? r.trigger_fall_ns : r.trigger_rise_ns);
      out.exposure_start_x = r.trigger_rise_x;
      out.exposure_end_x = r.trigger_fall_x;
    }
    out.t_center = p.plan.t_center;
    out.t_final = n ? out.t.back() : 0.0;
    out.delta = p.msg.delta;
    out.amplitude = p.msg.amplitude;
    return out;
  }

  // A positioning move from where the carriage is to `target` (rest to rest), or none when it is
  // there already (within half a step). Throws InvalidArgument with the reason; nothing moves.
  std::optional<Prepared> prepare_positioning(double target, double speed) const {
    require_finite("move_to position", target);
    require_finite("move_to speed", speed);
    if (speed < 0) throw InvalidArgument("move_to speed", speed, "must be >= 0 (0: ~positioning_speed)");
    const double v = speed > 0 ? speed : positioning_speed_;
    const StageLimits& L = stage_.limits;
    if (L.v_max > 0) require_at_most("move_to speed (stage v_max)", v, L.v_max);
    require_in_range("move_to position (soft travel limit)", target, L.travel_min, L.travel_max);
    const double here = position();
    Prepared p;
    p.msg.trajectory_id = "move_to " + number(target) + " mm";
    p.msg.header.frame_id = stage_.frames.stage_base;
    p.plan.move = plan_positioning_move(here, target, v, positioning_accel_, 0.0, L.travel_min,
                                        L.travel_max);
    if (std::fabs(target - here) < 0.5 / drive_.steps_per_mm) return std::nullopt;
    p.plan.t_final = p.plan.move.t_end();
    p.plan.t_center = 0.5 * p.plan.t_final;
    p.plan.peak_speed = std::min(v, std::sqrt(positioning_accel_ * std::fabs(target - here)));
    p.plan.peak_accel = positioning_accel_;
    p.schedule = build_step_schedule(p.plan.move, drive_, home_position_, count_.load());
    validate_step_schedule(p.schedule);  // too fast for the drive: names step, time, max speed
    return p;
  }

  bool on_move_to(MoveTo::Request& req, MoveTo::Response& res) {
    double duration = 0;
    {
      std::lock_guard<std::mutex> lock(goal_mutex_);
      res.final_position = position();
      res.success = false;
      if (busy_) {
        res.message = "busy: executing '" + active_id_ + "'; cancel it or wait";
        NODELET_WARN_STREAM("move_to refused: " << res.message);
        return true;
      }
      if (!enabled_) {
        res.message = "the drive is disabled; call ~enable first";
        return true;
      }
      std::optional<Prepared> p;
      try {
        p = prepare_positioning(req.position, req.speed);
      } catch (const std::exception& e) {
        res.message = std::string("bad move: ") + e.what();
        NODELET_WARN_STREAM("move_to refused: " << res.message);
        return true;
      }
      if (!p) {
        res.success = true;
        res.message = "already at " + number(res.final_position) + " mm";
        return true;
      }
      duration = p->plan.t_final;
      busy_ = true;
      cancel_requested_ = false;
      active_id_ = p->msg.trajectory_id;
      active_goal_.reset();
      positioning_done_ = false;
      job_ = std::make_unique<Job>(Job{std::nullopt, std::move(*p)});
    }
    job_cv_.notify_all();
    std::unique_lock<std::mutex> lock(goal_mutex_);
    if (!idle_cv_.wait_for(lock, std::chrono::duration<double>(duration + lead_time_ + 30.0),
                           [this] { return positioning_done_; })) {
      executor_->request_stop("move_to did not end in time");
      res.message = "the positioning move did not end within " + number(duration + 30.0) + " s; stopping";
      return true;
    }
    res.success = positioning_result_.success;
    res.final_position = positioning_result_.final_position;
    res.message = positioning_result_.message;
    return true;
  }

  // ---------------------------------------------------------------- services
  bool wait_idle(double timeout_s) {
    std::unique_lock<std::mutex> lock(goal_mutex_);
    return idle_cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [this] { return !busy_; });
  }

  bool on_stop(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    bool moving;
    {
      std::lock_guard<std::mutex> lock(goal_mutex_);
      moving = busy_;
      if (moving) executor_->request_stop("stop service");
    }
    if (moving && !wait_idle(30.0)) {
      res.success = false;
      res.message = "stop requested but the stage did not report rest within 30 s";
      return true;
    }
    res.success = true;
    res.message = (moving ? "stopped at " : "at rest at ") + number(position()) + " mm";
    return true;
  }

  bool on_enable(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    std::lock_guard<std::mutex> lock(goal_mutex_);
    try {
      if (!busy_) set_enable(true);
      res.success = true;
      res.message = "drive enabled";
    } catch (const std::exception& e) {
      res.success = false;
      res.message = e.what();
    }
    return true;
  }

  bool on_disable(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    std::lock_guard<std::mutex> lock(goal_mutex_);
    if (busy_) {
      res.success = false;
      res.message = "moving: call ~stop (or cancel the goal) before disabling";
      return true;
    }
    try {
      set_enable(false);
      res.success = true;
      res.message = "drive disabled";
    } catch (const std::exception& e) {
      res.success = false;
      res.message = e.what();
    }
    return true;
  }

  // ---------------------------------------------------------------- state out
  void publish_joint_state() {
    const bool moving = executor_->busy();
    const ExecutorProgress pr = executor_->progress();
    const double x = position();
    const ros::Time now = ros::Time::now();
    sensor_msgs::JointState js;
    js.header.stamp = now;
    js.name = {joint_name_};
    js.position = {x * kMetresPerMm};
    js.velocity = {moving ? pr.velocity * kMetresPerMm : 0.0};
    joint_pub_.publish(js);
    geometry_msgs::TransformStamped tf;
    tf.header.stamp = now;
    tf.header.frame_id = stage_.frames.stage_base;
    tf.child_frame_id = stage_.frames.carriage;
    tf.transform.translation.x = x * kMetresPerMm;
    tf.transform.rotation.w = 1.0;
    tf_.sendTransform(tf);
  }

  void publish_static_camera() {
    geometry_msgs::TransformStamped tf;
    tf.header.stamp = ros::Time::now();
    tf.header.frame_id = stage_.frames.carriage;
    tf.child_frame_id = stage_.frames.camera;
    tf.transform.translation.x = camera_xyz_[0];
    tf.transform.translation.y = camera_xyz_[1];
    tf.transform.translation.z = camera_xyz_[2];
    tf2::Quaternion q;
    q.setRPY(camera_rpy_[0], camera_rpy_[1], camera_rpy_[2]);
    tf.transform.rotation.x = q.x();
    tf.transform.rotation.y = q.y();
    tf.transform.rotation.z = q.z();
    tf.transform.rotation.w = q.w();
    static_tf_.sendTransform(tf);
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& st) {
    st.add("backend", backend_->name());
    st.add("enabled", enabled_ ? "true" : "false");
    st.add("moving", executor_->busy() ? "true" : "false");
    st.add("position_mm", position());
    st.add("home_position_mm", home_position_);
    st.add("steps_per_mm", drive_.steps_per_mm);
    st.add("max_speed_mm_s", drive_.max_speed());
    st.add("drive_rule_violations", backend_->rule_violations());
    int level = diagnostic_msgs::DiagnosticStatus::OK;
    std::string summary = enabled_ ? "ready" : "disabled";
    if (mock_) {
      // Homing check: the mock knows where the carriage really is.
      const double truth = mock_->position();
      st.add("mock_carriage_position_mm", truth);
      if (!executor_->busy() && std::fabs(truth - position()) > 1.0 / drive_.steps_per_mm) {
        level = diagnostic_msgs::DiagnosticStatus::WARN;
        summary = "position lost: mock carriage at " + number(truth) + " mm, commanded " + number(position()) + " mm";
      }
    }
    std::lock_guard<std::mutex> lock(diag_mutex_);
    if (have_result_) {
      const ExecutionResult& r = last_result_;
      st.add("last_move_valid", r.valid ? "true" : "false");
      st.add("lateness_p50_us", r.stats.p50_us);
      st.add("lateness_p99_us", r.stats.p99_us);
      st.add("lateness_max_us", r.stats.max_us);
      st.add("lateness_over_threshold", r.stats.over_threshold);
      st.add("lateness_threshold_us", r.stats.threshold_us);
      st.add("realtime", r.realtime.realtime() ? "true" : "false");
      for (const auto& w : r.realtime.warnings) st.add("realtime_warning", w);
      for (const auto& f : last_faults_) st.add("fault", f);
      if (!r.valid || !last_faults_.empty()) {
        level = std::max<int>(level, diagnostic_msgs::DiagnosticStatus::WARN);
        summary = "last move: " + (last_faults_.empty() ? std::string("invalid") : last_faults_.front());
      } else if (!r.realtime.realtime() && level == diagnostic_msgs::DiagnosticStatus::OK) {
        level = diagnostic_msgs::DiagnosticStatus::WARN;
        summary = "no real-time scheduling: " + (r.realtime.warnings.empty() ? std::string("?") : r.realtime.warnings.front());
      }
    }
    if (mock_ && mock_->disconnected()) {
      level = diagnostic_msgs::DiagnosticStatus::ERROR;
      summary = "drive disconnected";
    }
    st.summary(level, summary);
  }

  // ---------------------------------------------------------------- members
  StageConfig stage_;
  std::string backend_name_;
  DriveConfig drive_;
  ExecutorConfig exec_cfg_;
  TriggerConfig trigger_;
  MockDriveConfig mock_cfg_;
  GpiodDriveConfig gpiod_cfg_;
  double spin_us_ = 0, lead_time_ = 0.05, home_position_ = 0, joint_state_rate_ = 50;
  double positioning_speed_ = 50, positioning_accel_ = 500;
  double executed_dt_ = 0.001, sample_tolerance_ = 1e-6;
  double camera_xyz_[3] = {0, 0, 0}, camera_rpy_[3] = {0, 0, 0};
  bool enable_on_start_ = true;
  std::string joint_name_ = "carriage";

  std::unique_ptr<Clock> clock_;
  std::unique_ptr<DriveBackend> backend_;
  MockDrive* mock_ = nullptr;
  std::unique_ptr<StepExecutor> executor_;
  std::atomic<std::int64_t> count_{0};
  std::atomic<bool> enabled_{false};

  std::mutex goal_mutex_;
  std::condition_variable idle_cv_;
  bool busy_ = false;
  std::atomic<bool> cancel_requested_{false};
  std::string active_id_;
  std::unique_ptr<GoalHandle> active_goal_;
  struct Job {
    std::optional<GoalHandle> gh;  // none: a ~move_to positioning move
    Prepared prepared;
  };
  std::unique_ptr<Job> job_;
  bool positioning_done_ = false;                // ~move_to: its move has ended
  ExecuteTrajectoryResult positioning_result_;   // ... with this outcome
  std::condition_variable job_cv_;
  bool quit_ = false;
  std::thread worker_;

  std::mutex diag_mutex_;
  ExecutionResult last_result_;
  std::vector<std::string> last_faults_;
  bool have_result_ = false;

  ros::Publisher joint_pub_, commanded_pub_, exposure_pub_, executed_pub_, executed_path_pub_;
  tf2_ros::TransformBroadcaster tf_;
  tf2_ros::StaticTransformBroadcaster static_tf_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::Timer diag_timer_, joint_timer_;
  ros::ServiceServer stop_srv_, enable_srv_, disable_srv_, move_to_srv_;
  std::unique_ptr<Server> server_;
};

}  // namespace erfinv_stage

PLUGINLIB_EXPORT_CLASS(erfinv_stage::StageDriverNodelet, nodelet::Nodelet)
