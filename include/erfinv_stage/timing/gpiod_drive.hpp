// The STR4 on Linux GPIO lines (libgpiod v1): STEP, DIR, ENABLE and TRIGGER, each on a chip
// offset with its own active-low option. Open loop: the drive reports nothing back.
// Active-low is applied here (physical = active XOR active_low), not by libgpiod's request
// flag, so the edge logic is the same code under test and on the bench.
#pragma once

#include <array>
#include <memory>
#include <string>

#include "erfinv_stage/timing/drive_backend.hpp"
#include "erfinv_stage/timing/gpiod_line.hpp"

namespace erfinv_stage {

struct GpiodLineConfig {
  int offset = -1;         // line offset on the chip; -1 = not wired (writes are dropped)
  bool active_low = false;
};

struct GpiodDriveConfig {
  std::string chip = "gpiochip0";
  std::string consumer = "erfinv_stage";
  // Indexed by DriveLine: STEP, DIR, ENABLE, TRIGGER. STEP and DIR must be wired.
  std::array<GpiodLineConfig, kDriveLineCount> lines;
};

class GpiodDrive : public DriveBackend {
 public:
  // Opens the wired lines with libgpiod at their inactive level. Throws BackendError.
  explicit GpiodDrive(const GpiodDriveConfig& config);
  // With lines already opened (tests: recording fakes). lines[i] may be null if not wired.
  GpiodDrive(const GpiodDriveConfig& config, std::array<std::unique_ptr<GpioLine>, kDriveLineCount> lines);

  std::string name() const override { return "gpiod"; }
  void write(DriveLine line, bool active, std::int64_t t_ns) override;
  const GpiodDriveConfig& config() const { return config_; }
  // Physical level for a logical one on `line`.
  int physical(DriveLine line, bool active) const;

 private:
  void check() const;
  GpiodDriveConfig config_;
  std::array<std::unique_ptr<GpioLine>, kDriveLineCount> lines_;
};

}  // namespace erfinv_stage
