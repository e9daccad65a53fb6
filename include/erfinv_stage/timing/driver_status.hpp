// The stage driver's health, without ROS (the nodelet hands it to diagnostic_updater): the
// values a lab checks and one level with its reason, worst first:
//   ERROR  the (mock) drive is disconnected;
//   WARN   the mock carriage is more than a step from the commanded position at rest (position
//          lost), the last move was invalid or had faults, or it ran without real-time
//          scheduling;
//   OK     "ready", or "disabled".
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "erfinv_stage/timing/drive_config.hpp"
#include "erfinv_stage/timing/mock_drive.hpp"
#include "erfinv_stage/timing/stage_driver.hpp"

namespace erfinv_stage {

struct DriverStatus {
  enum class Level { kOk = 0, kWarn = 1, kError = 2 };
  Level level = Level::kOk;
  std::string summary;
  std::vector<std::pair<std::string, std::string>> values;
};

// mock: the backend when it is the mock (it knows the true carriage), else null. The executor's
// own values (MotionExecutor::status, e.g. HAL's servo period and FIFO) are added as they are.
DriverStatus driver_status(const StageDriver& driver, const DriveConfig& drive, const MockDrive* mock);

}  // namespace erfinv_stage
