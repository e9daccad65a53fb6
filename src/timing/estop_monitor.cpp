#include "erfinv_stage/timing/estop_monitor.hpp"

#include <gpiod.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/timing/drive_backend.hpp"

namespace erfinv_stage {

namespace {

class GpiodEStop : public EStopInput {
 public:
  GpiodEStop(gpiod_chip* chip, gpiod_line* line, std::string label, bool active_low)
      : chip_(chip), line_(line), label_(std::move(label)), active_low_(active_low) {}
  ~GpiodEStop() override {
    gpiod_line_release(line_);
    gpiod_chip_close(chip_);
  }
  std::string name() const override { return label_; }
  bool active() override {
    const int v = gpiod_line_get_value(line_);
    if (v < 0) throw BackendError(label_ + ": gpiod_line_get_value failed: " + std::strerror(errno));
    return (v != 0) != active_low_;
  }

 private:
  gpiod_chip* chip_;
  gpiod_line* line_;
  std::string label_;
  bool active_low_;
};

}  // namespace

std::unique_ptr<EStopInput> open_gpiod_estop(const std::string& chip_name, unsigned int offset,
                                             bool active_low, const std::string& consumer) {
  const std::string label = "e-stop " + chip_name + " line " + std::to_string(offset);
  gpiod_chip* chip = chip_name.find('/') != std::string::npos ? gpiod_chip_open(chip_name.c_str())
                                                               : gpiod_chip_open_by_name(chip_name.c_str());
  if (!chip) throw BackendError(label + ": cannot open GPIO chip: " + std::strerror(errno));
  gpiod_line* line = gpiod_chip_get_line(chip, offset);
  if (!line || gpiod_line_request_input(line, consumer.c_str()) < 0) {
    const int e = errno;
    gpiod_chip_close(chip);
    throw BackendError(label + ": cannot request it as an input: " + std::strerror(e));
  }
  return std::make_unique<GpiodEStop>(chip, line, label, active_low);
}

EStopMonitor::EStopMonitor(EStopInput& input, StageDriver& driver, double poll_period, Log warn)
    : input_(input), driver_(driver), poll_period_(poll_period), warn_(std::move(warn)) {
  require_in_range("estop poll_period", poll_period_, 1e-5, 1.0);
  thread_ = std::thread([this] { run(); });
}

EStopMonitor::~EStopMonitor() {
  quit_ = true;
  if (thread_.joinable()) thread_.join();
}

bool EStopMonitor::read(std::string* why) {
  try {
    const bool on = input_.active();
    if (on) *why = input_.name() + " is active";
    active_.store(on);
    return on;
  } catch (const std::exception& e) {
    *why = std::string("cannot read the e-stop input (fail-safe: active): ") + e.what();
    active_.store(true);
    return true;
  }
}

void EStopMonitor::run() {
  const auto period = std::chrono::duration<double>(poll_period_);
  while (!quit_.load()) {
    std::string why;
    if (read(&why) && !driver_.estop_latched()) {
      const bool was_moving = driver_.emergency_stop(why);
      if (warn_) warn_("E-STOP: " + why + (was_moving ? "; stopping the move" : "") +
                       "; every move is refused until ~reset");
    }
    std::this_thread::sleep_for(period);
  }
}

std::string EStopMonitor::reset() {
  std::string why;
  if (read(&why)) return "e-stop not reset: " + why;
  driver_.reset_estop();
  return {};
}

}  // namespace erfinv_stage
