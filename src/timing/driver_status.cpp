#include "erfinv_stage/timing/driver_status.hpp"

#include <algorithm>
#include <cmath>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

DriverStatus driver_status(const StageDriver& driver, const DriveConfig& drive, const MockDrive* mock) {
  using Level = DriverStatus::Level;
  DriverStatus s;
  const auto add = [&](const std::string& key, const std::string& value) { s.values.emplace_back(key, value); };
  const auto flag = [](bool b) { return std::string(b ? "true" : "false"); };
  const auto raise = [&](Level level, const std::string& why) {
    if (level > s.level) {
      s.level = level;
      s.summary = why;
    }
  };
  const bool enabled = driver.enabled(), moving = driver.playing();
  const double x = driver.position();
  const MotionExecutor& executor = driver.executor();
  add("backend", executor.name());
  add("enabled", flag(enabled));
  add("moving", flag(moving));
  add("position_mm", number(x));
  add("home_position_mm", number(driver.carriage().home_position()));
  add("steps_per_mm", number(drive.steps_per_mm));
  add("max_speed_mm_s", number(drive.max_speed()));
  add("drive_rule_violations", std::to_string(executor.rule_violations()));
  for (const auto& kv : executor.status()) add(kv.first, kv.second);
  add("position_known", flag(driver.position_known()));
  add("estop_latched", flag(driver.estop_latched()));
  s.summary = enabled ? "ready" : "disabled";
  if (!driver.position_known())
    raise(Level::kWarn, "position unknown: home the carriage and call ~assert_position");
  if (mock) {
    const double truth = mock->position();
    add("mock_carriage_position_mm", number(truth));
    if (!moving && std::fabs(truth - x) > drive.step_mm())
      raise(Level::kWarn, "position lost: mock carriage at " + number(truth) + " mm, commanded " +
                              number(x) + " mm");
  }
  if (const std::optional<JobReport> last = driver.last_report()) {
    const ExecutionResult& r = last->execution;
    add("last_move_valid", flag(r.valid));
    add("lateness_p50_us", number(r.stats.p50_us));
    add("lateness_p99_us", number(r.stats.p99_us));
    add("lateness_max_us", number(r.stats.max_us));
    add("lateness_over_threshold", std::to_string(r.stats.over_threshold));
    add("lateness_threshold_us", number(r.stats.threshold_us));
    add("realtime", flag(r.realtime.realtime()));
    for (const auto& w : r.realtime.warnings) add("realtime_warning", w);
    for (const auto& f : last->faults) add("fault", f);
    if (!r.valid || !last->faults.empty()) {
      // Replaces a position-lost warning: the last move's fault is the likelier cause.
      s.level = std::max(s.level, Level::kWarn);
      s.summary = "last move: " + (last->faults.empty() ? std::string("invalid") : last->faults.front());
    } else if (!r.realtime.realtime()) {
      raise(Level::kWarn, "no real-time scheduling: " +
                              (r.realtime.warnings.empty() ? std::string("?") : r.realtime.warnings.front()));
    }
  }
  if (driver.estop_latched()) {
    s.level = Level::kError;
    s.summary = "E-STOP latched: " + driver.estop_reason() + " (~reset)";
  }
  if (mock && mock->disconnected()) {
    s.level = Level::kError;
    s.summary = "drive disconnected";
  }
  return s;
}

}  // namespace erfinv_stage
