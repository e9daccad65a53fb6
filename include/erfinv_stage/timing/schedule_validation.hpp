// The drive's timing rules, checked on a whole schedule before anything moves.
#pragma once

#include "erfinv_stage/timing/step_schedule.hpp"

namespace erfinv_stage {

// Throws InvalidArgument at the first violation: step times not strictly increasing, a step
// interval shorter than the drive's minimum (max step rate, pulse width), a STEP inactive time
// below the minimum pulse width, DIR setup or hold too short, a bad trigger pulse, or an edge
// (or t_end) beyond kMaxScheduleSpan of t_begin, the engine's clock range. The
// message names the offending step, its time and the largest speed the drive config allows
// (also given as nearest_feasible() for speed violations).
void validate_step_schedule(const StepSchedule& schedule);

}  // namespace erfinv_stage
