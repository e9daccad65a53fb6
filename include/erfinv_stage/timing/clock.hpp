// The executor's time source. The same executor runs on CLOCK_MONOTONIC (real time, absolute
// deadlines via clock_nanosleep TIMER_ABSTIME) or on a simulated clock (instant and
// deterministic, for unit tests), so tests exercise the real code path.
#pragma once

#include <cstdint>
#include <functional>

namespace erfinv_stage {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual std::int64_t now_ns() const = 0;
  // Returns at or after the absolute time `deadline_ns` (the actual wake-up may be late).
  virtual void sleep_until(std::int64_t deadline_ns) = 0;
  virtual bool simulated() const = 0;
};

// CLOCK_MONOTONIC. With spin_ns > 0 it sleeps until spin_ns before the deadline and busy-waits
// the rest, trading one core for less wake-up jitter. Gaps of 10 us or less are always spun.
class MonotonicClock : public Clock {
 public:
  explicit MonotonicClock(std::int64_t spin_ns = 0) : spin_ns_(spin_ns) {}
  std::int64_t now_ns() const override;
  void sleep_until(std::int64_t deadline_ns) override;
  bool simulated() const override { return false; }
  static std::int64_t monotonic_now_ns();

 private:
  std::int64_t spin_ns_;
};

// Time moves only when someone sleeps: sleep_until jumps to the deadline, plus an optional
// injected lateness (a function of the wake-up count and deadline), to test late-edge handling.
class SimulatedClock : public Clock {
 public:
  using Lateness = std::function<std::int64_t(std::uint64_t wakeup, std::int64_t deadline_ns)>;
  explicit SimulatedClock(std::int64_t start_ns = 0, Lateness lateness = nullptr)
      : now_(start_ns), lateness_(std::move(lateness)) {}
  std::int64_t now_ns() const override { return now_; }
  void sleep_until(std::int64_t deadline_ns) override;
  bool simulated() const override { return true; }
  void advance(std::int64_t ns) { now_ += ns; }

 private:
  std::int64_t now_;
  Lateness lateness_;
  std::uint64_t wakeups_ = 0;
};

}  // namespace erfinv_stage
