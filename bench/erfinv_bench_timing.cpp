// erfinv_bench_timing: how well this machine holds a step schedule, and what the executor adds.
//
//   erfinv_bench_timing [--seconds 5] [--rate-hz 20000] [--spin-us 0] [--no-realtime]
//
// 1. The floor: a bare loop of clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) over the same
//    edge deadlines (STEP active at k / rate, inactive one pulse later), with the same thread
//    settings (SCHED_FIFO + mlockall when permitted, the same spin), recording the wake-up
//    lateness.
// 2. The executor: the same schedule played by StepExecutor on the mock STR4 in real time.
// The last line is one JSON object with both lateness distributions (us). The executor should
// be within ~20 % of the floor at p99: the schedule and backend add almost nothing.
#include <boost/program_options.hpp>

#include <time.h>

#include <cstdio>
#include <iostream>
#include <thread>
#include <vector>

#include "erfinv_stage/timing/clock.hpp"
#include "erfinv_stage/timing/lateness_stats.hpp"
#include "erfinv_stage/timing/mock_drive.hpp"
#include "erfinv_stage/timing/realtime.hpp"
#include "erfinv_stage/timing/step_executor.hpp"
#include "erfinv_stage/timing/step_schedule.hpp"

namespace po = boost::program_options;
using namespace erfinv_stage;

namespace {

// The bare floor loop, on its own thread with the given real-time settings.
LatenessStats floor_loop(const std::vector<std::int64_t>& offsets, const RealtimeConfig& rt,
                         std::int64_t spin_ns, double threshold_us, RealtimeStatus* status) {
  std::vector<std::int64_t> late(offsets.size());
  std::thread t([&] {
    *status = make_thread_realtime(rt);
    const std::int64_t start = MonotonicClock::monotonic_now_ns() + 500000000;  // as the executor's lead
    for (std::size_t i = 0; i < offsets.size(); ++i) {
      const std::int64_t deadline = start + offsets[i];
      const std::int64_t wake = deadline - spin_ns;
      timespec ts{static_cast<time_t>(wake / 1000000000LL), static_cast<long>(wake % 1000000000LL)};
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
      std::int64_t now = MonotonicClock::monotonic_now_ns();
      while (spin_ns > 0 && now < deadline) now = MonotonicClock::monotonic_now_ns();
      late[i] = now - deadline;
    }
  });
  t.join();
  return lateness_stats(std::move(late), threshold_us);
}

void print(const char* what, const LatenessStats& s) {
  std::printf("%-9s edges %llu  lateness p50 %.1f us  p99 %.1f us  max %.1f us  over %.0f us: %llu\n",
              what, static_cast<unsigned long long>(s.edges), s.p50_us, s.p99_us, s.max_us,
              s.threshold_us, static_cast<unsigned long long>(s.over_threshold));
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 5, rate = 20000, spin_us = 0, threshold_us = 100;
  int priority = 80;
  bool no_realtime = false;
  po::options_description d("erfinv_bench_timing options");
  d.add_options()("help,h", "this help")
      ("seconds", po::value(&seconds)->default_value(seconds), "length of each run, s")
      ("rate-hz", po::value(&rate)->default_value(rate), "step rate, steps/s")
      ("spin-us", po::value(&spin_us)->default_value(spin_us), "busy-wait the last N us before each deadline")
      ("priority", po::value(&priority)->default_value(priority), "SCHED_FIFO priority")
      ("threshold-us", po::value(&threshold_us)->default_value(threshold_us), "count edges later than this")
      ("no-realtime", po::bool_switch(&no_realtime), "do not try SCHED_FIFO / mlockall");
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, d), vm);
    po::notify(vm);
    if (vm.count("help")) {
      std::cout << d << "\n";
      return 0;
    }
    if (!(seconds > 0) || !(rate > 0) || spin_us < 0) throw std::invalid_argument("--seconds, --rate-hz must be > 0, --spin-us >= 0");
  } catch (const std::exception& e) {
    std::cerr << "erfinv_bench_timing: " << e.what() << "\n";
    return 2;
  }

  // A constant-rate schedule on the mock STR4 (160 steps/mm: 20 kHz = 125 mm/s).
  DriveConfig drive;
  drive.steps_per_mm = 160;
  // The drive's own limit, well above the schedule's rate (the STR4 takes far more): after a late
  // edge the executor may catch up at this rate. (At a limit just above the schedule's rate every
  // late step would push all later ones: the executor never lets the drive see a faster step.)
  drive.max_step_rate = 4 * rate;
  drive.min_pulse_width = 2.5e-6;
  drive.step_pulse_width = std::min(5e-6, 0.4 / rate);
  drive.min_pulse_width = std::min(drive.min_pulse_width, drive.step_pulse_width);
  const std::size_t n = static_cast<std::size_t>(seconds * rate);
  std::vector<double> t(n);
  std::vector<std::int8_t> dir(n, 1);
  for (std::size_t k = 0; k < n; ++k) t[k] = (k + 1) / rate;
  const StepSchedule schedule = step_schedule_from_times(drive, 0, 0, 0, seconds + 1 / rate, t, dir);
  std::vector<std::int64_t> offsets;
  for (const LineEdge& e : schedule.edges()) offsets.push_back(std::llround(e.t * 1e9));

  RealtimeConfig rt;
  rt.enabled = !no_realtime;
  rt.priority = priority;
  const std::int64_t spin_ns = static_cast<std::int64_t>(spin_us * 1e3);

  RealtimeStatus floor_rt;
  const LatenessStats floor = floor_loop(offsets, rt, spin_ns, threshold_us, &floor_rt);
  for (const auto& w : floor_rt.warnings) std::printf("warning: %s\n", w.c_str());
  print("floor", floor);

  MockDriveConfig mc;
  mc.drive = drive;
  MockDrive mock(mc);
  MonotonicClock clock(spin_ns);
  mock.write(DriveLine::kEnable, true, clock.now_ns());
  ExecutorConfig ec;
  ec.realtime = rt;
  ec.lateness_threshold_us = threshold_us;
  StepExecutor ex(mock, clock, ec);
  ex.start(schedule, clock.now_ns() + 500000000);  // room to validate and sort 2 edges/step
  const ExecutionResult r = ex.wait();
  for (const auto& w : r.realtime.warnings) std::printf("warning: %s\n", w.c_str());
  print("executor", r.stats);
  std::printf("executor: %zu steps, mock took %llu, rule violations %llu, realtime %s\n", r.steps_played,
              static_cast<unsigned long long>(mock.counters().steps_taken),
              static_cast<unsigned long long>(mock.rule_violations()), r.realtime.realtime() ? "yes" : "no");
  std::printf("{\"rate_hz\":%.0f,\"seconds\":%g,\"floor_p50_us\":%.2f,\"floor_p99_us\":%.2f,"
              "\"floor_max_us\":%.2f,\"executor_p50_us\":%.2f,\"executor_p99_us\":%.2f,"
              "\"executor_max_us\":%.2f}\n",
              rate, seconds, floor.p50_us, floor.p99_us, floor.max_us, r.stats.p50_us, r.stats.p99_us,
              r.stats.max_us);
  return 0;
}
