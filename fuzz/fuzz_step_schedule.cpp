// Step schedule building and validation (timing/): a fuzzed drive (steps/mm, rate, pulse and
// DIR timings) and trigger, then one of: the schedule of a planned capture (build_step_schedule
// -> validate_step_schedule -> compress_steps / decompress_steps), a schedule from raw step
// times (step_schedule_from_times -> validate_step_schedule), or a positioning move
// (PositioningJob::make). Refusals must be InvalidArgument; the step cap holds before the
// schedule is allocated (finding: --steps-per-mm 1e9 ended in bad_alloc).
#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/timing/positioning_job.hpp"
#include "erfinv_stage/timing/schedule_validation.hpp"
#include "erfinv_stage/timing/step_compression.hpp"
#include "erfinv_stage/timing/step_schedule.hpp"
#include "fuzz_input.hpp"

using namespace erfinv_stage;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  DriveConfig d;
  if (in.ConsumeBool()) d.steps_per_mm = fuzz::number(in, 160);
  if (in.ConsumeBool()) d.max_step_rate = fuzz::number(in, 20000);
  if (in.ConsumeBool()) d.min_pulse_width = fuzz::number(in, 2.5e-6);
  if (in.ConsumeBool()) d.step_pulse_width = fuzz::number(in, 5e-6);
  if (in.ConsumeBool()) d.dir_setup = fuzz::number(in, 5e-6);
  if (in.ConsumeBool()) d.dir_hold = fuzz::number(in, 5e-6);
  d.direction_polarity = in.ConsumeBool() ? 1 : -1;
  TriggerConfig trigger;
  trigger.enabled = in.ConsumeBool();
  trigger.mode = in.ConsumeBool() ? TriggerConfig::Mode::kWidth : TriggerConfig::Mode::kEdge;
  if (in.ConsumeBool()) trigger.pulse_width = fuzz::number(in, 1e-3);

  switch (in.ConsumeIntegralInRange<int>(0, 2)) {
    case 0: {
      CaptureRequest r;
      r.profile.name = in.PickValueInArray({"linear", "parabolic", "erfinv", "dwell"});
      r.profile.entry_speed = fuzz::number(in, 50);
      r.profile.gamma = in.ConsumeBool() ? 3.0 : fuzz::number(in, 3);
      r.xf = in.ConsumeBool() ? 120.0 : fuzz::number(in, 120);
      r.x_eps = in.ConsumeBool() ? 60.0 : fuzz::number(in, 60);
      r.t0 = in.ConsumeBool() ? 0.0 : fuzz::number(in, 1);
      fuzz::expect_refusal_only([&] {
        const CapturePlan plan = plan_capture(r);
        const StepSchedule s = build_step_schedule(plan, d, trigger);
        validate_step_schedule(s);
        CompressionConfig c;
        if (in.ConsumeBool()) c.max_error = fuzz::number(in, 1e-6);
        const CompressedSchedule packed = compress_steps(s, c);
        decompress_steps(packed);
      });
      break;
    }
    case 1: {
      const int n = in.ConsumeIntegralInRange<int>(0, 2000);
      std::vector<double> t;
      std::vector<std::int8_t> dir;
      double clock = 0;
      for (int k = 0; k < n && in.remaining_bytes() > 0; ++k) {
        clock += in.ConsumeBool() ? 1e-3 : fuzz::number(in, 1e-4);
        t.push_back(clock);
        dir.push_back(in.ConsumeBool() ? in.ConsumeIntegral<std::int8_t>() : 1);
      }
      if (in.ConsumeBool() && !dir.empty()) dir.pop_back();
      const double t_begin = in.ConsumeBool() ? 0.0 : fuzz::number(in, 1e-3);
      const double t_end = clock + (in.ConsumeBool() ? 1e-3 : fuzz::number(in, 1e-3));
      fuzz::expect_refusal_only([&] {
        const StepSchedule s =
            step_schedule_from_times(d, fuzz::number(in, 10), 0, t_begin, t_end, t, dir);
        validate_step_schedule(s);
      });
      break;
    }
    default: {
      StageSetup setup;
      setup.drive = d;
      setup.trigger = trigger;
      setup.limits.travel_min = 0;
      setup.limits.travel_max = in.ConsumeBool() ? 120.0 : fuzz::number(in, 120);
      setup.limits.v_max = in.ConsumeBool() ? 250.0 : fuzz::number(in, 250);
      setup.limits.a_max = in.ConsumeBool() ? 20000.0 : fuzz::number(in, 20000);
      if (in.ConsumeBool()) setup.positioning_speed = fuzz::number(in, 40);
      if (in.ConsumeBool()) setup.positioning_accel = fuzz::number(in, 1000);
      const double target = fuzz::number(in, 60), speed = in.ConsumeBool() ? 0.0 : fuzz::number(in, 40);
      fuzz::expect_refusal_only([&] {
        d.validate();
        const CarriagePosition carriage(d.grid(0.0), in.ConsumeIntegralInRange<std::int64_t>(-100, 100000));
        PositioningJob::make(target, speed, setup, carriage);
      });
    }
  }
  return 0;
}
