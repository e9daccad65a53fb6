// A job played through LinuxCNC HAL (backend `hal`): the stage driver is a HAL userspace
// component that streams one sample per servo period T (position, trigger, enable) into the
// realtime `streamer`, whose outputs drive a `stepgen` (software on a base thread, or a Mesa
// FPGA's) that makes the STEP/DIR pulses with hard timing. A `sampler` sends back, every tick,
// what the servo thread saw (stepgen position and counts, the trigger, the stream tick it
// played, the streamer's underruns): the executed motion, on the driver's clock.
//
// Playing a job (a thread of its own, never blocking on HAL):
//  - the samples are servo_samples() of the move, the exposure start on a tick (the plan is
//    shifted by less than T; the shift is in the result's detail);
//  - the FIFO is kept filled hal lead_time ahead; a full FIFO is skipped, never waited on;
//  - an underrun (the streamer found the FIFO empty mid-move: the writer fell behind) is a
//    fault: the move is invalid. The streamer holds the last sample and the stepgen stops on
//    it within its maxaccel (= the stage's a_max, set at start-up); the writer then ends the
//    stream with the trigger low at that position;
//  - a stop request streams a stop ramp at stop_deceleration from the last queued sample's
//    state (the samples already queued, up to lead_time, play first), then holds.
// Start-up (the constructor) fails with one line naming what is missing (HAL not running, a
// stream missing or of the wrong type, a stepgen pin or the servo thread absent, a servo
// period that differs), after setting the drive rules (steplen, stepspace, dirsetup, dirhold
// from the drive config), the scale and the limits on the stepgen and reading them back.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "erfinv_stage/timing/clock.hpp"
#include "erfinv_stage/timing/drive_config.hpp"
#include "erfinv_stage/timing/motion_executor.hpp"
#include "erfinv_stage/timing/pi_mutex.hpp"
#include "erfinv_stage/timing/realtime.hpp"
#include "erfinv_stage/timing/servo_samples.hpp"

namespace erfinv_stage {

class HalLink;
struct HalFeedback;

struct HalServoConfig {
  std::string component = "erfinv_stage";  // our HAL component's name
  // When set: attach only to the HAL session that scripts/erfinv_hal --session=TAG started
  // (it has the signal erfinv-s-TAG); another session is "not running" to this driver.
  std::string session;
  int streamer = 0, sampler = 0;            // FIFO numbers (streamer.N, sampler.N)
  std::string stepgen = "stepgen.0";        // the stepgen the stream drives
  std::string servo_thread = "servo";       // its period must be sampling.period
  std::string estop_signal;                 // HAL signal netted to <component>.estop ("": none)
  ServoSampling sampling;                   // T, position lead, interpolation bound
  double lead_time = 0.05;                  // s of samples queued ahead
  double stop_deceleration = 1000;          // mm/s^2, stop ramps
  double max_speed = 0, max_accel = 0;      // stepgen maxvel, maxaccel (mm/s, mm/s^2)
  DriveConfig drive;                        // scale, polarity, pulse timing (the drive rules)
  double home_position = 0;                 // mm: where the carriage is when the driver starts
  double settle_time = 0.1;                 // s after the last sample for the stepgen to arrive
  RealtimeConfig realtime;                  // the writer thread
  // Fault injection (tests): the writer stops writing at this tick of the next job for
  // stall_time s (-1: never).
  long long stall_at_tick = -1;
  double stall_time = 0.3;
  // When set: after each job, before its report, its tick record (ticks()) is written to this
  // file (write_ticks_csv). HAL's own account of the move, tick by tick: for a look at the
  // motion, and for tests that check the stream on HAL's tick grid.
  std::string tick_log;
  void validate() const;  // InvalidArgument naming the field
};

class HalServoExecutor : public MotionExecutor {
 public:
  // Connects to HAL and checks it (see above). Throws BackendError or InvalidArgument.
  HalServoExecutor(Clock& clock, HalServoConfig config);
  ~HalServoExecutor() override;

  std::string name() const override { return "hal"; }
  const RealtimeConfig& realtime() const override { return config_.realtime; }
  void check(const StageJob& job) const override;
  void clear_history() override;
  void start(std::shared_ptr<const StageJob> job, std::int64_t start_ns) override;
  bool busy() const override { return running_.load(); }
  ExecutionResult wait() override;
  void request_stop(const std::string& reason) override;
  ExecutorProgress progress() const override;
  void set_enabled(bool on, std::int64_t now_ns) override;
  std::vector<MotionSample> executed_motion(const StageJob& job,
                                            const ExecutionResult& result) const override;
  std::vector<std::string> faults() const override;
  std::uint64_t rule_violations() const override { return 0; }
  std::vector<std::pair<std::string, std::string>> status() const override;

  const HalServoConfig& config() const { return config_; }
  // The component's e-stop input pin (<component>.estop, TRUE = pressed). Any thread.
  bool estop_pin() const;
  // Per servo tick of the last job (from its first sample on), from the sampler: plan time of
  // the tick, executed position (counts), the planned position x(t) of the stream sample
  // played, the trigger pin, the time since the previous tick. For tests and benchmarks.
  struct Tick {
    double t = 0, x = 0, x_plan = 0;
    double x_cmd = 0;           // the position the streamer commanded this tick (stage mm)
    long long stream_tick = 0;  // the job's stream sample the streamer played (held: repeats)
    bool fresh = false;         // a new stream sample this tick (else the FIFO was empty)
    bool trigger = false;
    bool ramp = false;          // a stop-ramp, hold or settle tick (x_plan = x)
    double period = 0;          // s since the servo thread's previous run (late: > T)
  };
  std::vector<Tick> ticks() const;
  // The record as CSV, header `tick,t_s,period_s,stream_tick,fresh,ramp,trigger,x_cmd_mm,x_mm,
  // x_plan_mm` (one row per servo tick; t_s: plan time on the tick grid, so a late tick is late
  // only in its period_s). Throws InvalidArgument when the file cannot be written.
  static void write_ticks_csv(const std::string& path, const std::vector<Tick>& ticks);

 private:
  ExecutionResult play(const StageJob& job);
  void absorb(const HalFeedback& f, std::int64_t read_ns);
  double hal_x(double stage_x) const { return stage_x - config_.home_position + fb_origin_; }
  double stage_x_of_counts(std::int32_t counts) const;
  std::int64_t sample_time_ns(std::uint32_t sample) const;

  Clock& clock_;
  HalServoConfig config_;
  std::unique_ptr<HalLink> link_;
  double fb_origin_ = 0;        // stepgen position-fb (HAL mm) at home_position
  std::int32_t counts_origin_ = 0;
  double last_cmd_x_ = 0;       // HAL mm, last streamed position
  bool enabled_ = false;
  std::uint32_t next_tick_ = 1;  // stream ticks, unique per sample (0: never streamed)

  std::thread thread_;
  ExecutionResult result_;
  std::exception_ptr error_;
  std::atomic<bool> running_{false}, stop_requested_{false};
  mutable PiMutex mutex_;  // everything below
  std::string stop_reason_;
  std::vector<std::string> faults_;
  std::vector<Tick> ticks_;
  std::vector<MotionSample> motion_;
  std::int64_t sample_offset_ns_ = 0;  // clock time of sampler sample 0 (lower envelope)
  std::int64_t late_ns_ = 0;           // cumulative lateness of the servo ticks (timedelta)
  bool have_offset_ = false;
  std::uint32_t last_sample_ = 0;
  bool have_sample_ = false;
  std::uint64_t lost_samples_ = 0, underruns_total_ = 0;
  double max_following_error_ = 0;
  ExecutorProgress progress_;
};

}  // namespace erfinv_stage
