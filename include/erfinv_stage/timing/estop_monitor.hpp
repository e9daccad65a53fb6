// The e-stop input: a line that, when active, stops all motion and latches the driver until a
// reset (StageDriver::emergency_stop / reset_estop). EStopInput is the interface a backend feeds:
// a libgpiod input line here (open_gpiod_estop), a HAL pin in a HAL backend, a fake in tests.
// EStopMonitor polls it on a thread of its own, so a stuck ROS callback queue cannot delay it.
// Fail-safe: an input that cannot be read counts as active.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "erfinv_stage/timing/stage_driver.hpp"

namespace erfinv_stage {

class EStopInput {
 public:
  virtual ~EStopInput() = default;
  virtual std::string name() const = 0;
  // True while the e-stop is pressed. Throws BackendError when the line cannot be read.
  virtual bool active() = 0;
};

// An input read by a function: a HAL pin of the driver's component (backend hal).
class ReadEStop : public EStopInput {
 public:
  ReadEStop(std::string name, std::function<bool()> read) : name_(std::move(name)), read_(std::move(read)) {}
  std::string name() const override { return name_; }
  bool active() override { return read_(); }

 private:
  std::string name_;
  std::function<bool()> read_;
};

// An input whose state is set from outside: the mock backend's simulated e-stop button (the
// stage driver's ~mock/estop topic), or a test's. Any thread.
class SettableEStop : public EStopInput {
 public:
  explicit SettableEStop(std::string name) : name_(std::move(name)) {}
  std::string name() const override { return name_; }
  bool active() override { return pressed_.load(); }
  void set(bool pressed) { pressed_.store(pressed); }

 private:
  std::string name_;
  std::atomic<bool> pressed_{false};
};

// An input line of a GPIO chip (libgpiod v1, gpiod_line_request_input); `active_low`: a low
// level is the pressed state (the usual normally-closed wiring to ground). Throws BackendError
// naming the chip, the offset and the OS error.
std::unique_ptr<EStopInput> open_gpiod_estop(const std::string& chip, unsigned int offset,
                                             bool active_low, const std::string& consumer);

class EStopMonitor {
 public:
  using Log = std::function<void(const std::string&)>;
  // Polls `input` every `poll_period` s (> 0, <= 1); both must outlive the monitor.
  EStopMonitor(EStopInput& input, StageDriver& driver, double poll_period, Log warn = nullptr);
  ~EStopMonitor();
  EStopMonitor(const EStopMonitor&) = delete;
  EStopMonitor& operator=(const EStopMonitor&) = delete;

  bool active() const { return active_.load(); }  // as last read
  // Clears the driver's latch unless the input is active (read now); "" on success, else why not.
  std::string reset();

 private:
  bool read(std::string* why);
  void run();

  EStopInput& input_;
  StageDriver& driver_;
  double poll_period_;
  Log warn_;
  std::atomic<bool> active_{false}, quit_{false};
  std::thread thread_;
};

}  // namespace erfinv_stage
