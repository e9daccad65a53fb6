#include "erfinv_stage/timing/clock.hpp"

#include <time.h>

#include <algorithm>
#include <cerrno>

namespace erfinv_stage {

std::int64_t MonotonicClock::monotonic_now_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

std::int64_t MonotonicClock::now_ns() const { return monotonic_now_ns(); }

// A gap this short (a STEP pulse width, a DIR setup) is always spun: a clock_nanosleep wake-up
// costs tens of us on a stock kernel, which would stretch every pulse and, once late, keep the
// executor from ever catching up.
constexpr std::int64_t kAlwaysSpinNs = 10000;

void MonotonicClock::sleep_until(std::int64_t deadline_ns) {
  if (deadline_ns - monotonic_now_ns() <= kAlwaysSpinNs) {
    while (monotonic_now_ns() < deadline_ns) {
    }
    return;
  }
  const std::int64_t wake = deadline_ns - spin_ns_;
  if (wake > monotonic_now_ns()) {
    timespec ts;
    ts.tv_sec = static_cast<time_t>(wake / 1000000000LL);
    ts.tv_nsec = static_cast<long>(wake % 1000000000LL);
    // Absolute deadline: an interrupted sleep is resumed against the same deadline, no drift.
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }
  if (spin_ns_ > 0)
    while (monotonic_now_ns() < deadline_ns) {
    }
}

void SimulatedClock::sleep_until(std::int64_t deadline_ns) {
  const std::int64_t late = lateness_ ? std::max<std::int64_t>(0, lateness_(wakeups_, deadline_ns)) : 0;
  ++wakeups_;
  now_ = std::max(now_, deadline_ns) + late;
}

}  // namespace erfinv_stage
