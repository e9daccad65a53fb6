// Richardson-Lucy per-iteration time on a 1936x1216 float image (the paper's sensor), for the
// erfinv PSF (8 px/mm, gamma 3 mm, v_e 50 mm/s: 51 taps along rows) and a 65x65 Gaussian:
// 1 and 2 threads, zero and symmetric boundaries, plain and accelerated, with and without a
// cancel flag polled between iterations.
//   erfinv_bench_rl [--benchmark_filter=erfinv] [--benchmark_min_time=0.5]
// Counter s/iter = seconds per RL iteration (ITERS RL iterations per benchmark run).
#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

#include <atomic>

#include "erfinv_stage/core/exposure_profile.hpp"
#include "erfinv_stage/core/profile_factory.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "erfinv_stage/deconvolution/richardson_lucy.hpp"

using namespace erfinv_stage;

namespace {

constexpr int kRlIterations = 5;

const cv::Mat& observed() {
  static const cv::Mat img = [] {
    cv::Mat m(1216, 1936, CV_32F);
    cv::RNG(1).fill(m, cv::RNG::UNIFORM, 0.05, 0.95);
    cv::GaussianBlur(m, m, cv::Size(0, 0), 3.0);
    return m;
  }();
  return img;
}

const cv::Mat& erfinv_psf() {
  static const cv::Mat k = [] {
    ProfileSpec spec;
    spec.name = "erfinv";
    spec.gamma = 3.0;
    spec.entry_speed = 50.0;
    return psf_from_profile(*make_profile(spec), 8.0).kernel;
  }();
  return k;
}

const cv::Mat& gaussian65() {
  static const cv::Mat k = [] {
    cv::Mat g = cv::getGaussianKernel(65, 8.0, CV_32F);
    return cv::Mat(g * g.t());
  }();
  return k;
}

// args: threads, boundary (0 zero, 1 symmetric), accelerate, variant (1: a cancel flag is
// polled between iterations, as a node that can be cancelled sets it, never raised here;
// 2: the one-row-at-a-time solver)
void run(benchmark::State& state, const cv::Mat& psf) {
  RlOptions o;
  o.iterations = kRlIterations;
  o.threads = static_cast<int>(state.range(0));
  o.boundary = state.range(1) ? RlBoundary::Symmetric : RlBoundary::Zero;
  o.accelerate = state.range(2) != 0;
  std::atomic<bool> cancel{false};
  if (state.range(3) == 1) o.cancelled = [&cancel] { return cancel.load(std::memory_order_relaxed); };
  // 2: a stopping rule never met (1e-30) keeps the row engine on its one-row-at-a-time solver,
  // the engine before rows were interleaved: the same work, side by side.
  if (state.range(3) == 2) o.stop_relative_change = 1e-30;
  std::string engine;
  for (auto _ : state) {
    RlResult r = richardson_lucy(observed(), psf, o);
    benchmark::DoNotOptimize(r.image.data);
    engine = r.engine;
  }
  state.counters["s/iter"] = benchmark::Counter(
      kRlIterations, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.SetLabel(engine + (o.accelerate ? " accelerated " : " ") + to_string(o.boundary) + " " +
                 std::to_string(psf.rows) + "x" + std::to_string(psf.cols) +
                 (o.cancelled ? " cancel-poll" : "") +
                 (state.range(3) == 2 ? " one-row-at-a-time" : ""));
}

void BM_rl_erfinv51(benchmark::State& state) { run(state, erfinv_psf()); }
void BM_rl_gauss65(benchmark::State& state) { run(state, gaussian65()); }

void args(benchmark::internal::Benchmark* b) {
  b->ArgNames({"threads", "symmetric", "accel", "poll"});
  for (int t : {1, 2})
    for (int s : {0, 1}) b->Args({t, s, 0, 0});
  b->Args({2, 1, 1, 0});
  b->Args({1, 0, 1, 0});
  b->Args({1, 1, 0, 1});  // beside {1, 1, 0, 0}: the cost of polling a cancel flag
  for (int t : {1, 2}) b->Args({t, 0, 0, 2});  // beside {t, 0, 0, 0}: interleaved rows
  b->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(0.2);
}

}  // namespace

BENCHMARK(BM_rl_erfinv51)->Apply(args);
BENCHMARK(BM_rl_gauss65)->Apply(args);
BENCHMARK_MAIN();
