#include "erfinv_stage/ros/stage_driver_params.hpp"

#include <sched.h>

#include <algorithm>
#include <cmath>

namespace erfinv_stage {

using namespace params;

MockFaults load_mock_faults(const ros::NodeHandle& pnh) {
  MockFaults f;
  f.torque_accel_limit = get_non_negative(pnh, "mock/torque_accel_limit", 0.0);
  f.lag = get_in_range(pnh, "mock/lag", 0.0, 0.0, 1.0);
  f.scale_error = get_in_range(pnh, "mock/scale_error", 0.0, -0.5, 0.5);
  f.trigger_latency = get_in_range(pnh, "mock/trigger_latency", 0.0, 0.0, 1.0);
  f.stall_after_steps = get_int_in_range(pnh, "mock/stall_after_steps", -1, -1, 1 << 30);
  f.disconnect_after_edges = get_int_in_range(pnh, "mock/disconnect_after_edges", -1, -1, 1 << 30);
  f.missed_steps = get_int_in_range(pnh, "mock/missed_steps", 0, 0, 1 << 30);
  f.missed_steps_after = get_int_in_range(pnh, "mock/missed_steps_after", 0, 0, 1 << 30);
  f.hiccup_us = get_in_range(pnh, "mock/hiccup_us", 0.0, 0.0, 1e6);
  f.hiccup_after_edges = get_int_in_range(pnh, "mock/hiccup_after_edges", 200, 1, 1 << 30);
  f.hiccup_moves = get_int_in_range(pnh, "mock/hiccup_moves", 1, 0, 1000000);
  return f;
}

StageDriverParams load_stage_driver_params(const ros::NodeHandle& pnh) {
  StageDriverParams p;
  p.stage = load_stage_config(pnh);
  const StageLimits& L = p.stage.limits;
  p.backend = get_one_of(pnh, "backend", "mock", {"mock", "gpiod", "hal"});

  DriveConfig& d = p.setup.drive;
  d.steps_per_mm = get_positive(pnh, "steps_per_mm", 160.0);
  d.direction_polarity = p.stage.axis_direction;
  d.min_pulse_width = get_positive(pnh, "min_pulse_width_us", 2.5) * 1e-6;
  d.step_pulse_width = get_positive(pnh, "step_pulse_width_us", 5.0) * 1e-6;
  d.dir_setup = get_non_negative(pnh, "dir_setup_us", 5.0) * 1e-6;
  d.dir_hold = get_non_negative(pnh, "dir_hold_us", 5.0) * 1e-6;
  d.max_step_rate = get_positive(pnh, "max_step_rate", 20000.0);
  try {
    d.validate();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(pnh.resolveName("drive"), "", e.what());
  }

  ExecutorConfig& x = p.executor;
  x.realtime.enabled = get_bool(pnh, "realtime", true);
  x.realtime.priority = get_int_in_range(pnh, "realtime_priority", 80, 1, 99);
  x.realtime.lock_memory = get_bool(pnh, "lock_memory", true);
  x.realtime.cpu = get_int_in_range(pnh, "cpu_affinity", -1, -1, CPU_SETSIZE - 1);
  x.realtime.prefault_heap =
      static_cast<std::size_t>(get_int_in_range(pnh, "prefault_heap_mb", 0, 0, 4096)) << 20;
  p.spin_us = get_in_range(pnh, "spin_us", 0.0, 0.0, 10000.0);
  x.lateness_threshold_us = get_positive(pnh, "lateness_threshold_us", 100.0);
  x.abort_lateness_us = get_non_negative(pnh, "abort_lateness_us", 5000.0);
  x.stop_deceleration = get_non_negative(pnh, "stop_deceleration", 0.0);
  if (x.stop_deceleration == 0) x.stop_deceleration = L.a_max;
  if (!(x.stop_deceleration > 0))
    throw InvalidArgument(pnh.resolveName("stop_deceleration"), "0",
                          "must be > 0 when the stage has no a_max (a stop needs a ramp)");
  p.driver.lead_time = get_in_range(pnh, "lead_time", 0.05, 0.001, 5.0);
  p.driver.progress_period = get_in_range(pnh, "progress_period", 0.005, 0.001, 0.1);
  p.driver.progress_priority = get_int_in_range(pnh, "progress_realtime_priority", 0, 0, 98);
  if (p.driver.progress_priority >= x.realtime.priority)
    throw InvalidArgument(pnh.resolveName("progress_realtime_priority"), p.driver.progress_priority,
                          "must be below realtime_priority (" + std::to_string(x.realtime.priority) +
                              "): the step thread comes first");
  p.driver.position_known_at_start = get_bool(pnh, "position_known_at_start", false);
  p.driver.heartbeat_timeout = get_in_range(pnh, "heartbeat_timeout", 1.0, 0.0, 3600.0);
  p.estop.offset = get_int_in_range(pnh, "estop/offset", -1, -1, 1023);
  p.estop.chip = get_string(pnh, "estop/chip", "gpiochip0");
  p.estop.active_low = get_bool(pnh, "estop/active_low", true);
  p.estop.poll_period = get_in_range(pnh, "estop/poll_period", 0.001, 1e-4, 0.1);
  // "": a gpiod line when estop/offset is set, else none. hal: the component's estop pin;
  // mock: the ~mock/estop topic (a simulated button, backend mock only).
  p.estop.source = get_one_of(pnh, "estop/source", p.estop.offset >= 0 ? "gpiod" : "none",
                              {"none", "gpiod", "hal", "mock"});
  if (p.estop.source == "gpiod" && p.estop.offset < 0)
    throw InvalidArgument(pnh.resolveName("estop/offset"), "-1", "must be a line offset (>= 0) for estop/source gpiod");
  if ((p.estop.source == "hal" || p.estop.source == "mock") && p.estop.source != p.backend)
    throw InvalidArgument(pnh.resolveName("estop/source"), p.estop.source,
                          "needs backend " + p.estop.source + " (backend is " + p.backend + ")");

  StageSetup& s = p.setup;
  s.limits = L;
  s.positioning_speed = get_positive(pnh, "positioning_speed", 50.0);
  s.positioning_accel = get_positive(pnh, "positioning_accel", 500.0);
  s.max_move_duration = get_in_range(pnh, "max_move_duration", 600.0, 0.1, 86400.0);
  if (L.v_max > 0 && s.positioning_speed > L.v_max)
    throw InvalidArgument(pnh.resolveName("positioning_speed"), number(s.positioning_speed),
                          "must be <= the stage's v_max " + number(L.v_max) + " mm/s");
  if (L.a_max > 0 && s.positioning_accel > L.a_max)
    throw InvalidArgument(pnh.resolveName("positioning_accel"), number(s.positioning_accel),
                          "must be <= the stage's a_max " + number(L.a_max) + " mm/s^2");
  s.trigger.enabled = get_bool(pnh, "trigger_enabled", true);
  s.trigger.mode = get_one_of(pnh, "trigger_mode", "width", {"width", "edge"}) == "width"
                       ? TriggerConfig::Mode::kWidth
                       : TriggerConfig::Mode::kEdge;
  s.trigger.pulse_width = get_positive(pnh, "trigger_pulse_width", 0.001);
  // pulse_train: short frames of the same camera before and after the exposure pulse.
  s.trigger.pre_frames = get_int_in_range(pnh, "trigger/pre_frames", 0, 0, 1000);
  s.trigger.post_frames = get_int_in_range(pnh, "trigger/post_frames", 0, 0, 1000);
  s.trigger.min_frame_period = get_in_range(pnh, "trigger/camera_min_frame_period", 0.002, 0.0, 10.0);
  s.trigger.frame_period = get_in_range(pnh, "trigger/frame_period", 0.01,
                                        std::max(s.trigger.min_frame_period, 1e-6), 10.0);
  s.trigger.frame_width = get_in_range(pnh, "trigger/frame_width", 0.001, d.min_pulse_width,
                                       s.trigger.frame_period);
  if (s.trigger.frame_width >= s.trigger.frame_period)
    throw InvalidArgument(pnh.resolveName("trigger/frame_width"), number(s.trigger.frame_width),
                          "must be < trigger/frame_period " + number(s.trigger.frame_period) + " s");
  if (s.trigger.pre_frames + s.trigger.post_frames > 0 && s.trigger.mode != TriggerConfig::Mode::kWidth)
    throw InvalidArgument(pnh.resolveName("trigger/pre_frames"), std::to_string(s.trigger.pre_frames),
                          "frame pulses need trigger_mode width");
  p.psf.px_per_mm = get_positive(pnh, "psf/px_per_mm", p.psf.px_per_mm);
  p.psf.angle_deg = get_in_range(pnh, "psf/angle_deg", p.psf.angle_deg, -360.0, 360.0);
  p.psf.max_l1 = get_in_range(pnh, "psf/max_l1", p.psf.max_l1, 0.0, 2.0);

  p.home_position = get_double(pnh, "home_position", 0.0);
  if (std::isfinite(L.travel_min) && (p.home_position < L.travel_min || p.home_position > L.travel_max))
    throw InvalidArgument(pnh.resolveName("home_position"), number(p.home_position),
                          "must be within the travel [" + number(L.travel_min) + ", " +
                              number(L.travel_max) + "] mm");
  p.enable_on_start = get_bool(pnh, "enable_on_start", true);
  p.joint_state_rate = get_in_range(pnh, "joint_state_rate", 50.0, 1.0, 1000.0);
  p.joint_name = get_string(pnh, "joint_name", "carriage");
  p.executed_sample_dt = get_in_range(pnh, "executed_sample_dt", 0.001, 1e-5, 0.1);
  p.truth_sample_dt = get_in_range(pnh, "truth_sample_dt", p.executed_sample_dt, 1e-5, 0.1);
  p.early_exposure_margin = get_in_range(pnh, "early_exposure_margin", 0.01, 0.0, 1.0);
  p.early_motion_margin = get_in_range(pnh, "early_motion_margin", 0.06, 0.0, 1.0);
  p.truth_slice_period = get_in_range(pnh, "truth_slice_period", 0.005, 0.001, 1.0);
  p.feedback_period = get_in_range(pnh, "feedback_period", 0.05, 0.001, 10.0);
  p.lateness_max_points = get_int_in_range(pnh, "lateness_max_points", 2000, 2, 1000000);
  p.setup.sample_tolerance = get_in_range(pnh, "sample_tolerance", 1e-6, 1e-12, 1.0);
  p.camera_xyz = {get_double(pnh, "camera_x", 0.0), get_double(pnh, "camera_y", 0.0),
                  get_double(pnh, "camera_z", 0.05)};
  p.camera_rpy = {get_double(pnh, "camera_roll", 0.0), get_double(pnh, "camera_pitch", 0.0),
                  get_double(pnh, "camera_yaw", 0.0)};

  if (p.backend == "mock") {
    p.mock.faults = load_mock_faults(pnh);
    p.mock.drive = d;
    p.mock.home_position = p.home_position;
  } else if (p.backend == "hal") {
    HalServoConfig& h = p.hal;
    h.component = get_string(pnh, "hal/component", "erfinv_stage");
    h.session = get_string(pnh, "hal/session", "");
    h.streamer = get_int_in_range(pnh, "hal/streamer", 0, 0, 7);
    h.sampler = get_int_in_range(pnh, "hal/sampler", 0, 0, 7);
    h.stepgen = get_string(pnh, "hal/stepgen", "stepgen.0");
    h.servo_thread = get_string(pnh, "hal/servo_thread", "servo");
    if (pnh.hasParam("hal/estop_signal")) h.estop_signal = get_string(pnh, "hal/estop_signal", "");  // unset: none
    h.sampling.period = get_in_range(pnh, "hal/servo_period", 0.001, 1e-5, 0.1);
    h.sampling.position_lead =
        get_in_range(pnh, "hal/position_lead_periods", kStepgenLagPeriods, 0.0, 100.0) * h.sampling.period;
    h.sampling.max_interpolation_error_px = get_positive(pnh, "hal/max_interpolation_error_px", 0.05);
    h.sampling.px_per_mm = get_positive(pnh, "hal/px_per_mm", 8.0);
    h.lead_time = get_in_range(pnh, "hal/lead_time", 0.05, 2 * h.sampling.period, 0.9);
    h.settle_time = get_in_range(pnh, "hal/settle_time", 0.1, 0.0, 10.0);
    h.stall_at_tick = get_int_in_range(pnh, "hal/stall_at_tick", -1, -1, 1 << 30);
    h.stall_time = get_in_range(pnh, "hal/stall_time", 0.3, 0.0, 60.0);
    h.tick_log = get_string(pnh, "hal/tick_log", "");
    h.stop_deceleration = x.stop_deceleration;
    h.max_speed = L.v_max > 0 ? std::min(L.v_max, d.max_speed()) : d.max_speed();
    h.max_accel = L.a_max > 0 ? L.a_max : x.stop_deceleration;
    h.drive = d;
    h.home_position = p.home_position;
    h.realtime = x.realtime;
    p.hal_connect_timeout = get_in_range(pnh, "hal/connect_timeout", 15.0, 0.0, 300.0);
  } else {
    p.gpiod.chip = get_string(pnh, "gpiod/chip", "gpiochip0");
    p.gpiod.consumer = get_string(pnh, "gpiod/consumer", "erfinv_stage");
    const char* names[kDriveLineCount] = {"step", "dir", "enable", "trigger"};
    const int defaults[kDriveLineCount] = {17, 27, 22, 23};
    for (int i = 0; i < kDriveLineCount; ++i) {
      const std::string key = std::string("gpiod/") + names[i];
      p.gpiod.lines[i].offset = get_int_in_range(pnh, key + "_offset", defaults[i], -1, 1023);
      p.gpiod.lines[i].active_low = get_bool(pnh, key + "_active_low", false);
    }
  }
  return p;
}

std::unique_ptr<DriveBackend> make_drive_backend(const StageDriverParams& params) {
  if (params.backend == "mock") return std::make_unique<MockDrive>(params.mock);
  if (params.backend == "hal") return nullptr;
  return std::make_unique<GpiodDrive>(params.gpiod);
}

}  // namespace erfinv_stage
