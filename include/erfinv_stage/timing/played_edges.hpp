// What the edges played so far tell while a schedule still plays (EdgeLog, fed in the order
// played): the executed motion, sample for sample the one executed_motion() gives for the whole
// play (but for a stop ramp's steps, whose count only the result's final count fixes), and the
// exposure trigger's edges with the commanded position at each, as the ExecutionResult will
// report them (the executor reads the position after the last STEP active edge).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "erfinv_stage/timing/drive_backend.hpp"
#include "erfinv_stage/timing/edge_log.hpp"
#include "erfinv_stage/timing/step_schedule.hpp"

namespace erfinv_stage {

class PlayedEdges {
 public:
  // `start_ns`: the clock time the schedule's t_begin plays at (the execution's start).
  PlayedEdges(std::shared_ptr<const StepSchedule> schedule, std::int64_t start_ns);

  // The next edges; appends the motion samples they give to *motion (the first call also the
  // schedule's start position at start_ns, as executed_motion()).
  void add(const EdgeRecord* edges, std::size_t n, std::vector<MotionSample>* motion);
  void add(const std::vector<EdgeRecord>& edges, std::vector<MotionSample>* motion) {
    add(edges.data(), edges.size(), motion);
  }

  std::size_t edges() const { return edges_; }
  // A stop-ramp edge came (stop, abort): the play ends early, the motion's end is not final.
  bool stopping() const { return stopping_; }
  // The exposure trigger (frame pulses aside); -1 while it has not happened.
  std::int64_t trigger_rise_ns() const { return rise_ns_; }
  std::int64_t trigger_fall_ns() const { return fall_ns_; }
  double trigger_rise_x() const { return rise_x_; }
  double trigger_fall_x() const { return fall_x_; }
  // The fall was the stop's (dropped before its time): the exposure is void.
  bool trigger_fell_on_stop() const { return fall_on_stop_; }

 private:
  std::shared_ptr<const StepSchedule> schedule_;
  StepGrid grid_;
  std::int64_t start_ns_;
  std::size_t edges_ = 0;
  std::int64_t count_;
  double position_;  // commanded, after the last STEP active edge
  bool stopping_ = false, fall_on_stop_ = false;
  std::int64_t rise_ns_ = -1, fall_ns_ = -1;
  double rise_x_ = 0, fall_x_ = 0;
};

}  // namespace erfinv_stage
