// HAL's own record of a job, one row per servo tick (HalServoExecutor::ticks(), or its
// hal/tick_log CSV), for the HAL tests (test_timing's HalBackend and the hal_stage rostest):
// reading it back, and how late each tick ran.
//
// On a non-real-time kernel the servo thread runs late now and then, and then runs the missed
// ticks back to back (rtapi keeps its absolute schedule). A late tick is late on the clock, not
// on the stream: tick k still plays sample k. So the stream is checked on the tick grid, and the
// clock only through the lateness HAL measured (timedelta: each tick's period).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "erfinv_stage/core/trajectory.hpp"
#include "erfinv_stage/timing/hal_servo_executor.hpp"

namespace erfinv_stage {
namespace test {

using HalTick = HalServoExecutor::Tick;

// Reads HalServoExecutor::write_ticks_csv's file; empty when it cannot be read.
inline std::vector<HalTick> read_hal_ticks_csv(const std::string& path) {
  std::vector<HalTick> ticks;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return ticks;  // header
  while (std::getline(in, line)) {
    HalTick t;
    long long k = 0, stream_tick = 0;
    int fresh = 0, ramp = 0, trigger = 0;
    if (std::sscanf(line.c_str(), "%lld,%lf,%lf,%lld,%d,%d,%d,%lf,%lf,%lf", &k, &t.t, &t.period, &stream_tick,
                    &fresh, &ramp, &trigger, &t.x_cmd, &t.x, &t.x_plan) != 10)
      return {};
    t.stream_tick = stream_tick;
    t.fresh = fresh != 0;
    t.ramp = ramp != 0;
    t.trigger = trigger != 0;
    ticks.push_back(t);
  }
  return ticks;
}

// s: how much later than its place on the grid tick k ran, relative to the record's first tick
// (the sum of its periods minus k T). The driver's clock mapping puts tick k at t_k + this.
inline std::vector<double> cumulative_lateness(const std::vector<HalTick>& ticks, double T) {
  std::vector<double> late(ticks.size(), 0.0);
  for (std::size_t k = 1; k < ticks.size(); ++k) late[k] = late[k - 1] + ticks[k].period - T;
  return late;
}

// s: how much later tick k ran than the earliest-aligned tick before it (cumulative lateness
// minus its running minimum): 0 on a well-timed stretch, L through a burst of late ticks.
inline std::vector<double> relative_lateness(const std::vector<HalTick>& ticks, double T) {
  std::vector<double> late = cumulative_lateness(ticks, T);
  double lowest = 0;
  for (double& l : late) {
    lowest = std::min(lowest, l);
    l -= lowest;
  }
  return late;
}

// The following error allowed at tick k (mm): 2 steps (1 for the counts, 1 for the base thread's
// jitter; docs/MATH.md §6.1) plus kLatenessFactor x the peak planned speed x the largest relative
// lateness over ticks k-10 .. k. Through a late burst the stepgen keeps stepping at its last
// frequency, so it runs ahead by about v L, and its correction overshoots too (measured up to
// 1.4 v L on a load-19 2-core VM; allowed 2 v L). On a well-timed stretch it is 2 steps.
// window_late (when given): that largest lateness L, s.
constexpr int kLateWindowTicks = 10;
constexpr double kLatenessFactor = 2.0;
inline double following_allowance(const std::vector<HalTick>& ticks, const std::vector<double>& relative_late,
                                  const Trajectory& move, std::size_t k, double step,
                                  double* window_late = nullptr) {
  double L = 0, v = 0;
  for (std::size_t j = k >= kLateWindowTicks ? k - kLateWindowTicks : 0; j <= k; ++j) {
    L = std::max(L, relative_late[j]);
    v = std::max(v, std::fabs(move.state(ticks[j].t).v));
  }
  if (window_late) *window_late = L;
  return 2 * step + kLatenessFactor * v * L;
}

}  // namespace test
}  // namespace erfinv_stage
