// One interface for every drive backend (mock STR4, libgpiod lines, later a pulse-generator
// MCU): the executor writes logical line edges at the times its clock gives. The mock is a
// simulated line behind this same interface, so it runs the real executor code path.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "erfinv_stage/timing/step_schedule.hpp"

namespace erfinv_stage {

// The backend can no longer drive its lines (disconnected chip, dead USB link). The executor
// stops playing at once and reports it; nothing more can be sent.
class BackendError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A sample of carriage motion on the executor's clock (ns).
struct MotionSample {
  std::int64_t t_ns = 0;
  double x = 0;  // mm
};

class DriveBackend {
 public:
  virtual ~DriveBackend() = default;
  virtual std::string name() const = 0;
  // A new move starts: forget the recorded ground truth, faults and counters of the last one.
  virtual void clear_history() {}
  // Called once before a schedule plays (reserve buffers; no allocation while playing).
  virtual void prepare(const StepSchedule& /*schedule*/) {}
  // Set `line` to its logical level `active`. `t_ns` is the executor clock's time of the edge.
  // Throws BackendError when the line is gone.
  virtual void write(DriveLine line, bool active, std::int64_t t_ns) = 0;
  // Ground truth of the carriage, where the backend knows it (the mock does; open-loop GPIO
  // does not and returns false).
  virtual bool ground_truth(std::vector<MotionSample>* /*motion*/) const { return false; }
  // The ground truth from sample `from` on, appended to *out, while a move plays (a reader polls
  // it without copying the whole); *recorded: the samples recorded so far (below `from`: the
  // history was cleared since). False where there is none.
  virtual bool ground_truth_since(std::size_t /*from*/, std::vector<MotionSample>* /*out*/,
                                  std::size_t* /*recorded*/) const {
    return false;
  }
  // Problems the backend saw (rule violations, lost steps, faults), human-readable.
  virtual std::vector<std::string> faults() const { return {}; }
  // Drive-rule violations seen at the drive's inputs (a real drive would lose those steps).
  virtual std::uint64_t rule_violations() const { return 0; }
};

}  // namespace erfinv_stage
