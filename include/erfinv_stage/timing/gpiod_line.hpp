// One output line of a GPIO chip, physical level. The libgpiod v1 implementation sits behind
// this so that GpiodDrive's edge logic can be tested with a recording fake (no chip here).
#pragma once

#include <memory>
#include <string>

namespace erfinv_stage {

class GpioLine {
 public:
  virtual ~GpioLine() = default;
  // Throws BackendError when the line cannot be driven.
  virtual void set_value(int physical) = 0;
};

// Requests `offset` on `chip` (name like "gpiochip0", or a path) as an output with the given
// initial physical value, via gpiod_chip_open_by_name / gpiod_line_request_output (libgpiod v1).
// Throws BackendError naming the chip, the offset and the OS error.
std::unique_ptr<GpioLine> open_gpiod_output(const std::string& chip, unsigned int offset,
                                            int initial_physical, const std::string& consumer);

}  // namespace erfinv_stage
