// The step schedule as CSV for erfinv_plan --step-times: header `index,t_s,x_mm,dir`, one row
// per step; t_s relative to the move's t0, when the carriage reaches x_mm (its position after
// that step); dir +1 / -1.
#pragma once

#include <ostream>
#include <string>

#include "erfinv_stage/timing/step_schedule.hpp"

namespace erfinv_stage {

void write_step_times_csv(std::ostream& out, const StepSchedule& schedule, double t0);
// Throws InvalidArgument when the file cannot be written.
void write_step_times_csv(const std::string& path, const StepSchedule& schedule, double t0);

}  // namespace erfinv_stage
