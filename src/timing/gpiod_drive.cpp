#include "erfinv_stage/timing/gpiod_drive.hpp"

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

void GpiodDrive::check() const {
  for (DriveLine l : {DriveLine::kStep, DriveLine::kDir})
    if (config_.lines[static_cast<int>(l)].offset < 0)
      throw InvalidArgument(std::string("gpiod ") + to_string(l) + " offset",
                            config_.lines[static_cast<int>(l)].offset, "must be wired (>= 0)");
  for (int i = 0; i < kDriveLineCount; ++i)
    for (int j = i + 1; j < kDriveLineCount; ++j)
      if (config_.lines[i].offset >= 0 && config_.lines[i].offset == config_.lines[j].offset)
        throw InvalidArgument(std::string("gpiod ") + to_string(static_cast<DriveLine>(j)) + " offset",
                              config_.lines[j].offset,
                              std::string("is already used by ") + to_string(static_cast<DriveLine>(i)));
}

GpiodDrive::GpiodDrive(const GpiodDriveConfig& config) : config_(config) {
  check();
  for (int i = 0; i < kDriveLineCount; ++i)
    if (config_.lines[i].offset >= 0)
      lines_[i] = open_gpiod_output(config_.chip, static_cast<unsigned>(config_.lines[i].offset),
                                    physical(static_cast<DriveLine>(i), false), config_.consumer);
}

GpiodDrive::GpiodDrive(const GpiodDriveConfig& config,
                       std::array<std::unique_ptr<GpioLine>, kDriveLineCount> lines)
    : config_(config), lines_(std::move(lines)) {
  check();
  for (int i = 0; i < kDriveLineCount; ++i)
    if (config_.lines[i].offset >= 0 && !lines_[i])
      throw InvalidArgument(std::string("gpiod ") + to_string(static_cast<DriveLine>(i)) + " line",
                            config_.lines[i].offset, "is configured but was not opened");
}

int GpiodDrive::physical(DriveLine line, bool active) const {
  return (active != config_.lines[static_cast<int>(line)].active_low) ? 1 : 0;
}

void GpiodDrive::write(DriveLine line, bool active, std::int64_t /*t_ns*/) {
  auto& l = lines_[static_cast<int>(line)];
  if (l) l->set_value(physical(line, active));
}

}  // namespace erfinv_stage
