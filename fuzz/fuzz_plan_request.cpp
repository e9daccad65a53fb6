// The plan request, from bytes to plan_capture (what ~plan, erfinv_plan and a capture goal
// reach), then what a planned capture is used for: its PSF at a fuzzed px_per_mm and its
// sampled trajectory at a fuzzed dt. Every refusal must be an InvalidArgument; the caps of
// core/resource_limits.hpp must hold before anything is allocated.
#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/core/profile_factory.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "fuzz_input.hpp"

using namespace erfinv_stage;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  CaptureRequest r;
  const auto names = profile_names();
  r.profile.name = in.ConsumeBool() ? names[in.ConsumeIntegralInRange<std::size_t>(0, names.size() - 1)]
                                    : in.ConsumeRandomLengthString(16);
  r.profile.tau = fuzz::number(in, 0.5);
  r.profile.gamma = fuzz::number(in, 3);
  r.profile.entry_speed = fuzz::number(in, 50);
  if (in.ConsumeBool()) r.profile.delta = fuzz::number(in, 1);
  const int table = in.ConsumeIntegralInRange<int>(0, 8);
  for (int k = 0; k < table; ++k) {
    r.profile.table_y.push_back(fuzz::number(in, 1));
    r.profile.table_value.push_back(fuzz::number(in, 1));
  }
  r.x0 = fuzz::number(in, 1);
  r.xf = fuzz::number(in, 120);
  r.x_eps = fuzz::number(in, 60);
  r.t0 = in.ConsumeBool() ? 0.0 : fuzz::number(in, 1);
  r.paper_timing = in.ConsumeBool();
  if (in.ConsumeBool()) {
    r.limits.travel_min = fuzz::number(in, 1);
    r.limits.travel_max = fuzz::number(in, 120);
    r.limits.v_max = fuzz::number(in, 250);
    r.limits.a_max = fuzz::number(in, 20000);
    r.limits.j_max = in.ConsumeBool() ? 0.0 : fuzz::number(in, 1e6);
  }
  const double px_per_mm = fuzz::number(in, 50);
  const double angle = fuzz::number(in, 90);
  const double dt = fuzz::number(in, 1e-3);
  fuzz::expect_refusal_only([&] {
    const CapturePlan plan = plan_capture(r);
    fuzz::expect_refusal_only([&] { psf_from_profile(*plan.profile, px_per_mm, angle); });
    fuzz::expect_refusal_only([&] { plan.move.sample(dt); });
  });
  return 0;
}
