// The exposure window of a capture on the plan's time base: the trigger is high from `start` to
// `end` (s), and the PSF is centred on `x_eps` (mm), the window's centre position.
#pragma once

namespace erfinv_stage {

struct ExposureWindow {
  double start = 0, end = 0;  // s, plan time
  double x_eps = 0;           // mm, the PSF centre
  double duration() const { return end - start; }
};

}  // namespace erfinv_stage
