// Where the driver has put the carriage: a motor count on the stage's step grid (count 0 at
// home_position after homing). Commanded, not measured: the steps are open loop. Thread-safe:
// the stage driver's worker sets the count after each move, anyone reads it.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "erfinv_stage/timing/step_grid.hpp"

namespace erfinv_stage {

class CarriagePosition {
 public:
  // Throws InvalidArgument unless the grid's origin is finite and steps_per_mm > 0.
  explicit CarriagePosition(StepGrid grid, std::int64_t count = 0);

  const StepGrid& grid() const { return grid_; }
  double home_position() const { return grid_.x_origin; }
  std::int64_t count() const { return count_.load(); }
  double position() const { return grid_.position(count()); }  // mm
  void set_count(std::int64_t count) { count_.store(count); }

  // Within half a step of the carriage (StepGrid::at).
  bool at(double x) const { return grid_.at(x, count()); }
  // Throws InvalidArgument naming `what`, x and the carriage's position unless at(x).
  void require_at(const std::string& what, double x) const;

 private:
  StepGrid grid_;
  std::atomic<std::int64_t> count_;
};

}  // namespace erfinv_stage
