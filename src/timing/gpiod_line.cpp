#include <gpiod.h>

#include <cerrno>
#include <cstring>

#include "erfinv_stage/timing/drive_backend.hpp"
#include "erfinv_stage/timing/gpiod_line.hpp"

namespace erfinv_stage {

namespace {

class GpiodLine : public GpioLine {
 public:
  GpiodLine(gpiod_chip* chip, gpiod_line* line, std::string label)
      : chip_(chip), line_(line), label_(std::move(label)) {}
  ~GpiodLine() override {
    gpiod_line_release(line_);
    gpiod_chip_close(chip_);
  }
  void set_value(int physical) override {
    if (gpiod_line_set_value(line_, physical ? 1 : 0) < 0)
      throw BackendError(label_ + ": gpiod_line_set_value failed: " + std::strerror(errno));
  }

 private:
  gpiod_chip* chip_;
  gpiod_line* line_;
  std::string label_;
};

}  // namespace

std::unique_ptr<GpioLine> open_gpiod_output(const std::string& chip_name, unsigned int offset,
                                            int initial_physical, const std::string& consumer) {
  const std::string label = chip_name + " line " + std::to_string(offset);
  gpiod_chip* chip = chip_name.find('/') != std::string::npos ? gpiod_chip_open(chip_name.c_str())
                                                               : gpiod_chip_open_by_name(chip_name.c_str());
  if (!chip) throw BackendError(label + ": cannot open GPIO chip: " + std::strerror(errno));
  gpiod_line* line = gpiod_chip_get_line(chip, offset);
  if (!line) {
    const int e = errno;
    gpiod_chip_close(chip);
    throw BackendError(label + ": no such line: " + std::strerror(e));
  }
  if (gpiod_line_request_output(line, consumer.c_str(), initial_physical ? 1 : 0) < 0) {
    const int e = errno;
    gpiod_chip_close(chip);
    throw BackendError(label + ": gpiod_line_request_output failed: " + std::strerror(e));
  }
  return std::make_unique<GpiodLine>(chip, line, label);
}

}  // namespace erfinv_stage
