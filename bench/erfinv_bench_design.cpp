// The design step's cost (docs/recommendation.md): one restoration-error prediction, one RTD
// optimisation (NLopt SLSQP) and one recommendation, side by side with planning a closed-form
// profile (dwell) - what choosing the trajectory adds to planning it. Table I geometry, tau
// 0.5 s, gamma 3 mm, the natural-scene prior, sigma 0.002, 256 x 256 frame, 30 RL iterations.
//   erfinv_bench_design [--benchmark_filter=Optimal] [--benchmark_min_time=0.5]
// Counters: evaluations = predictor calls per design; candidates = rows of the recommendation.
#include <benchmark/benchmark.h>

#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "erfinv_stage/design/optimal_rtd.hpp"
#include "erfinv_stage/design/recommendation.hpp"
#include "erfinv_stage/design/restoration_error.hpp"

using namespace erfinv_stage;

namespace {

CaptureRequest capture(double v_e, double a_max) {
  CaptureRequest c;
  c.profile.tau = 0.5;
  c.profile.gamma = 3;
  c.profile.entry_speed = v_e;
  c.limits.a_max = a_max;
  return c;
}

RestorationModel model(int boundary) {
  RestorationModel m;
  m.boundary = boundary ? RlBoundary::Symmetric : RlBoundary::Zero;
  return m;
}

// The peer: plan dwell at 50 mm/s, unconstrained.
void BM_PlanDwell(benchmark::State& state) {
  CaptureRequest c = capture(50, 0);
  c.profile.name = "dwell";
  for (auto _ : state) benchmark::DoNotOptimize(plan_capture(c).t_final);
}
BENCHMARK(BM_PlanDwell)->Unit(benchmark::kMicrosecond);

// One predictor call on dwell's PSF (what every optimiser evaluation costs). arg: boundary.
void BM_PredictError(benchmark::State& state) {
  CaptureRequest c = capture(50, 0);
  c.profile.name = "dwell";
  const cv::Mat psf = psf_from_profile(*plan_capture(c).profile, 8).kernel;
  const RestorationErrorPredictor predictor(model(static_cast<int>(state.range(0))));
  for (auto _ : state) benchmark::DoNotOptimize(predictor.predict(psf).mse);
}
BENCHMARK(BM_PredictError)->Arg(0)->Arg(1)->ArgName("symmetric")->Unit(benchmark::kMicrosecond);

// One optimal design. args: v_e (mm/s), a_max (mm/s^2, 0 = none), boundary (0 zero, 1 sym.).
void BM_DesignOptimal(benchmark::State& state) {
  OptimalRtdRequest r;
  r.capture = capture(static_cast<double>(state.range(0)), static_cast<double>(state.range(1)));
  r.model = model(static_cast<int>(state.range(2)));
  int evaluations = 0;
  for (auto _ : state) {
    const OptimalRtd o = design_optimal_rtd(r);
    evaluations = o.evaluations;
    benchmark::DoNotOptimize(o.predicted.mse);
  }
  state.counters["evaluations"] = evaluations;
}
BENCHMARK(BM_DesignOptimal)
    ->ArgNames({"v_e", "a_max", "symmetric"})
    ->Args({50, 0, 1})
    ->Args({20, 300, 1})
    ->Args({50, 0, 0})
    ->Args({20, 300, 0})
    ->Unit(benchmark::kMillisecond);

// The whole recommendation over the entry speeds 20, 50 (10 candidates). args: a_max, boundary.
void BM_Recommend(benchmark::State& state) {
  RecommendationRequest r;
  r.capture = capture(50, static_cast<double>(state.range(0)));
  r.entry_speeds = {20, 50};
  r.model = model(static_cast<int>(state.range(1)));
  size_t candidates = 0;
  for (auto _ : state) {
    const Recommendation rec = recommend(r);
    candidates = rec.candidates.size();
    benchmark::DoNotOptimize(rec.pick);
  }
  state.counters["candidates"] = static_cast<double>(candidates);
}
BENCHMARK(BM_Recommend)
    ->ArgNames({"a_max", "symmetric"})
    ->Args({0, 1})
    ->Args({300, 1})
    ->Args({300, 0})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
