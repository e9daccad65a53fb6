#include "erfinv_stage/timing/carriage_position.hpp"

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

CarriagePosition::CarriagePosition(StepGrid grid, std::int64_t count) : grid_(grid), count_(count) {
  require_finite("home_position", grid_.x_origin);
  require_positive("steps_per_mm", grid_.steps_per_mm);
}

void CarriagePosition::require_at(const std::string& what, double x) const {
  const double here = position();
  if (!at(x))
    throw InvalidArgument(what, x,
                          "must be the carriage's position " + number(here) +
                              " mm (within half a step, " + number(grid_.half_step()) + " mm)",
                          here);
}

}  // namespace erfinv_stage
