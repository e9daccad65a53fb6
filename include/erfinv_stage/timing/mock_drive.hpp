// A simulated STR4 drive and carriage behind the DriveBackend interface: it sees the same logic
// edges a real drive would, at the executor's actual edge times, and
//  - checks every edge against the drive's rules (pulse width, step rate, DIR setup/hold) and
//    loses the step where a real drive could (counted as violations and lost steps);
//  - ignores steps while ENABLE is inactive;
//  - integrates the carriage position, one (possibly mis-scaled) step at a time;
//  - injects faults on request (missed steps above a torque/acceleration limit, constant lag,
//    steps_per_mm scale error, trigger latency, stall after N steps, disconnect after N edges);
//  - reports the executed motion (ground truth) and the camera's exposure times.
// Thread-safe: the executor thread writes, others read.
#pragma once

#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "erfinv_stage/timing/drive_backend.hpp"
#include "erfinv_stage/timing/pi_mutex.hpp"

namespace erfinv_stage {

struct MockFaults {
  // Steps that ask for more than this acceleration (from the last three step times) are missed,
  // as a stepper without the torque loses sync. mm/s^2; 0 = off.
  double torque_accel_limit = 0;
  double lag = 0;              // s: the carriage follows its steps this much later
  double scale_error = 0;      // relative: true steps_per_mm = nominal * (1 + scale_error)
  double trigger_latency = 0;  // s: the camera's exposure starts/ends this long after the edge
  std::int64_t stall_after_steps = -1;       // the carriage stops after N taken steps; -1 = off
  // missed_steps steps in a row are lost after the first missed_steps_after steps received (a
  // slip mid-move; 0 = off).
  std::int64_t missed_steps = 0, missed_steps_after = 0;
  std::int64_t disconnect_after_edges = -1;  // writes throw BackendError after N edges; -1 = off
  // A load hiccup: the write of edge hiccup_after_edges of a move holds the writing (step)
  // thread for hiccup_us, in the first hiccup_moves moves that reach it (0 us = off).
  double hiccup_us = 0;
  std::int64_t hiccup_after_edges = 200;
  int hiccup_moves = 1;
};

struct MockDriveConfig {
  DriveConfig drive;          // the rules the simulated drive checks, and nominal steps_per_mm
  double home_position = 0;   // mm, where the carriage is after home()
  MockFaults faults;
};

struct MockDriveCounters {
  std::uint64_t edges = 0;
  std::uint64_t steps_received = 0, steps_taken = 0, steps_lost = 0;
  std::uint64_t pulse_width_violations = 0;  // STEP active or inactive shorter than min_pulse_width
  std::uint64_t step_rate_violations = 0;    // STEP interval below 1/max_step_rate
  std::uint64_t dir_setup_violations = 0, dir_hold_violations = 0;
  std::uint64_t steps_while_disabled = 0;
  std::uint64_t torque_misses = 0, stall_misses = 0, injected_misses = 0;
  // Writes that found the state lock held by a reader (status, ground truth), and the longest
  // wait: time the step thread lost to another thread.
  std::uint64_t lock_waits = 0;
  std::int64_t lock_wait_max_ns = 0;
  std::uint64_t rule_violations() const {
    return pulse_width_violations + step_rate_violations + dir_setup_violations +
           dir_hold_violations;
  }
};

struct MockExposure {
  std::int64_t start_ns = -1, end_ns = -1;  // camera exposure (trigger edges + latency)
  std::int64_t rise_ns = -1, fall_ns = -1;  // the trigger edges themselves (actual write times)
};

class MockDrive : public DriveBackend {
 public:
  explicit MockDrive(MockDriveConfig config);

  std::string name() const override { return "mock"; }
  void prepare(const StepSchedule& schedule) override;
  void write(DriveLine line, bool active, std::int64_t t_ns) override;
  bool ground_truth(std::vector<MotionSample>* motion) const override;
  // Copies only the new samples, under the lock the step thread takes per edge (held for that
  // copy only; counted in lock_waits when the step thread found it held).
  bool ground_truth_since(std::size_t from, std::vector<MotionSample>* out,
                          std::size_t* recorded) const override;
  std::vector<std::string> faults() const override;
  std::uint64_t rule_violations() const override;

  // Back to the home position, counters and history cleared (faults stay configured).
  void home();
  // Clears history and counters but keeps the carriage where it is (start of a new move).
  void clear_history() override;
  void set_faults(const MockFaults& faults);

  double position() const;  // mm, ground truth now
  bool enabled() const;
  bool disconnected() const;
  MockDriveCounters counters() const;
  std::vector<MockExposure> exposures() const;
  const MockDriveConfig& config() const { return config_; }

 private:
  void take_step_locked(std::int64_t t_ns);
  void lose_step_locked();

  MockDriveConfig config_;
  mutable PiMutex mutex_;
  MockDriveCounters c_;
  bool level_[kDriveLineCount] = {false, false, false, false};
  std::int64_t last_edge_[kDriveLineCount];
  std::int64_t last_step_on_ = 0, prev_step_on_ = 0;  // actual times of the last two active edges
  bool have_step_ = false, have_prev_step_ = false;
  double last_step_velocity_ = 0;  // mm/s, from the last interval (signed)
  bool pending_step_ = false;      // the last step's pulse is still active
  // Where the carriage truly is: true_count_ steps on the true (mis-scaled) grid.
  StepGrid truth_;
  std::int64_t true_count_ = 0;
  bool disconnected_ = false;
  int hiccups_left_ = 0;
  bool faults_set_ = false;  // set_faults has run (the constructor's call is the first)
  std::vector<MotionSample> motion_;
  std::vector<MockExposure> exposures_;
};

}  // namespace erfinv_stage
