// erfinv_bench_hal: the same erfinv capture through the user-space executor (StepExecutor on the
// mock STR4, SCHED_FIFO thread, real time) and through LinuxCNC HAL (the hal backend: a stream
// into config/hal/sim.hal's software stepgen), side by side: lateness, following error and the
// L1 distance between the executed and the planned PSF (docs/MATH.md §6.1).
//
//   scripts/erfinv_hal config/hal/sim.hal &     # HAL first (its own terminal), then:
//   erfinv_bench_hal [--runs 3] [--px-per-mm 8] [--steps-per-mm 160]
//
// Lateness: user space, of every edge against its deadline; HAL, of every servo tick (timedelta:
// how much later than T it ran). Following error: |executed - planned| position, over the
// executed samples (user space: the mock carriage's true steps at their actual times; HAL: the
// stepgen's counts every tick). PSF: psf_from_samples of the executed motion over the executed
// trigger pulse against psf_from_profile (exact). Figures under load are lower bounds on what
// an idle lab PC does: give `uptime` with them.
#include <boost/program_options.hpp>

#include <cmath>
#include <cstdio>
#include <future>
#include <iostream>
#include <memory>
#include <string>

#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "erfinv_stage/core/psf_distance.hpp"
#include "erfinv_stage/timing/capture_job.hpp"
#include "erfinv_stage/timing/executed_motion.hpp"
#include "erfinv_stage/timing/hal_servo_executor.hpp"
#include "erfinv_stage/timing/mock_drive.hpp"
#include "erfinv_stage/timing/positioning_job.hpp"
#include "erfinv_stage/timing/stage_driver.hpp"

namespace po = boost::program_options;
using namespace erfinv_stage;

namespace {

CaptureRequest capture_request() {  // the lab's short capture: erfinv at 10 mm, v_e 50 mm/s
  CaptureRequest r;
  r.profile.name = "erfinv";
  r.profile.tau = 0.5;
  r.profile.gamma = 3.0;
  r.profile.entry_speed = 50;
  r.x0 = 0;
  r.xf = 20;
  r.x_eps = 10;
  r.limits.travel_min = 0;
  r.limits.travel_max = 120;
  r.limits.v_max = 250;
  r.limits.a_max = 20000;
  return r;
}

struct Figures {
  bool ok = false;
  std::string summary;
  double p50 = 0, p99 = 0, max = 0, following = 0, l1 = 0;
};

// One capture through `driver` (at x0), measured against the plan.
Figures measure(StageDriver& driver, const CapturePlan& plan, const StageSetup& setup, double px_per_mm) {
  auto done = std::make_shared<std::promise<JobReport>>();
  std::future<JobReport> f = done->get_future();
  StageDriver::Callbacks cb;
  cb.done = [done](const JobReport& r) { done->set_value(r); };
  const StageDriver::Submission sub = driver.submit([&](const CarriagePosition& c) {
    return CaptureJob::make("bench", plan.move.sample(0.002), plan, setup, c);
  }, cb);
  Figures out;
  if (sub.ticket == 0) {
    out.summary = "refused (" + std::to_string(static_cast<int>(sub.refused)) + ")";
    return out;
  }
  const JobReport rep = f.get();
  out.ok = rep.success;
  out.summary = rep.summary;
  out.p50 = rep.execution.stats.p50_us;
  out.p99 = rep.execution.stats.p99_us;
  out.max = rep.execution.stats.max_us;
  const ExecutedCapture ex = executed_capture(plan, rep.motion, rep.execution, rep.clock, 1e-4);
  std::vector<double> t, x;
  for (const TrajectoryState& s : ex.samples) {
    t.push_back(s.t);
    x.push_back(s.x);
    if (s.t >= plan.move.t_begin() && s.t <= plan.move.t_end())
      out.following = std::max(out.following, std::fabs(s.x - plan.move.state(s.t).x));
  }
  const Psf planned = psf_from_profile(*plan.profile, px_per_mm);
  const Psf executed = psf_from_samples(t, x, ex.exposure_start, ex.exposure_end, plan.request.x_eps, px_per_mm);
  out.l1 = psf_l1_distance(executed.kernel, planned.kernel);
  // Back to x0 for the next run.
  driver.submit([&](const CarriagePosition& c) { return PositioningJob::make(plan.request.x0, 0.0, setup, c); },
                {});
  driver.wait_idle(30.0);
  return out;
}

void print(const char* who, int run, const Figures& f) {
  std::printf("%-10s run %d  %s  lateness p50 %7.1f p99 %7.1f max %7.1f us  following max %.4f mm  "
              "PSF L1 %.4f\n", who, run, f.ok ? "ok    " : "FAILED", f.p50, f.p99, f.max, f.following, f.l1);
  if (!f.ok) std::printf("           %s\n", f.summary.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 3;
  double px_per_mm = 8, steps_per_mm = 160;
  po::options_description d("erfinv_bench_hal");
  d.add_options()("help", "this help")("runs", po::value(&runs)->default_value(runs), "captures per executor")(
      "px-per-mm", po::value(&px_per_mm)->default_value(px_per_mm), "magnification")(
      "steps-per-mm", po::value(&steps_per_mm)->default_value(steps_per_mm),
      "drive resolution (sim.hal's software stepgen makes at most 25 kHz)");
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, d), vm);
    po::notify(vm);
  } catch (const std::exception& e) {
    std::cerr << "erfinv_bench_hal: " << e.what() << "\n";
    return 2;
  }
  if (vm.count("help")) {
    std::cout << d;
    return 0;
  }
  const CapturePlan plan = plan_capture(capture_request());
  StageSetup setup;
  setup.limits = plan.request.limits;
  setup.drive.steps_per_mm = steps_per_mm;
  MonotonicClock clock;
  std::printf("erfinv capture 0..20 mm, v_e 50 mm/s, tau 0.5 s; %g steps/mm, %g px/mm\n", steps_per_mm, px_per_mm);

  {  // The floor of the comparison: the plan itself, sampled every servo tick on the step grid.
    std::vector<double> t, x;
    for (double tt = plan.move.t_begin(); tt <= plan.move.t_end(); tt += 1e-3) {
      t.push_back(tt);
      x.push_back(std::round(plan.move.state(tt).x * steps_per_mm) / steps_per_mm);
    }
    const Psf floor = psf_from_samples(t, x, plan.exposure_start, plan.exposure_end, plan.request.x_eps, px_per_mm);
    std::printf("floor      the plan sampled every 1 ms on the step grid: PSF L1 %.4f\n",
                psf_l1_distance(floor.kernel, psf_from_profile(*plan.profile, px_per_mm).kernel));
  }
  double l1_user = 0, l1_hal = 0;
  {
    MockDriveConfig mc;
    mc.drive = setup.drive;
    MockDrive mock(mc);
    ExecutorConfig ec;
    ec.stop_deceleration = 2000;
    StageDriver driver(mock, clock, ec, setup.drive.grid(0.0), StageDriverConfig{0.05, 0.01, true});
    driver.set_enabled(true);
    for (int i = 0; i < runs; ++i) {
      const Figures f = measure(driver, plan, setup, px_per_mm);
      print("userspace", i, f);
      l1_user = std::max(l1_user, f.l1);
    }
  }
  try {
    HalServoConfig hc;
    hc.drive = setup.drive;
    hc.max_speed = std::min(setup.limits.v_max, setup.drive.max_speed());
    hc.max_accel = setup.limits.a_max;
    hc.stop_deceleration = 2000;
    hc.sampling.position_lead = kStepgenLagPeriods * hc.sampling.period;
    hc.sampling.px_per_mm = px_per_mm;
    HalServoExecutor hal(clock, hc);
    StageDriver driver(hal, clock, setup.drive.grid(0.0), StageDriverConfig{0.05, 0.01, true});
    driver.set_enabled(true);
    for (int i = 0; i < runs; ++i) {
      const Figures f = measure(driver, plan, setup, px_per_mm);
      print("hal-sim", i, f);
      l1_hal = std::max(l1_hal, f.l1);
    }
  } catch (const std::exception& e) {
    std::printf("hal-sim    not measured: %s\n", e.what());
    return 1;
  }
  std::printf("{\"psf_l1_userspace_max\": %.5f, \"psf_l1_hal_max\": %.5f, \"runs\": %d}\n", l1_user, l1_hal, runs);
  return 0;
}
