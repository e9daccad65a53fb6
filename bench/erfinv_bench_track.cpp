// Tracking throughput: frames per second of the translation trackers on one core.
// Target (issue 7): >= 300 frames/s for a 320x240 template (here in 640x480 frames of the
// Solvay scene, content moving ~3 px per frame with sub-pixel parts, 1% read noise).
// items_per_second is frames/s of CPU time (the process's own; on a loaded machine the wall
// time is longer). Run on one core:
//   OMP_NUM_THREADS=1 taskset -c 0 erfinv_bench_track [--benchmark_filter=...]
// The template tracker's cost is per template pixel and iteration (ViSP converges in 3-4
// iterations here), so `sampling` 2 (every 2nd pixel along each axis, the default) is ~2.5x
// faster than 1 at a still sub-0.01 px accuracy (test_motion).
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdio>
#include <vector>

#include "erfinv_stage/motion/translation_tracker.hpp"

using namespace erfinv_stage;

namespace {

const char* kScene =
    "/usr/share/visp-images-data/ViSP-images/Solvay/Solvay_conference_1927_Version2_2126x1463.png";

// 8-bit frames (as a camera delivers) of the scene moving back and forth along u.
std::vector<cv::Mat> frames(int n) {
  cv::Mat scene = cv::imread(kScene, cv::IMREAD_GRAYSCALE);
  if (scene.empty()) {
    std::fprintf(stderr, "cannot read %s\n", kScene);
    std::exit(1);
  }
  scene.convertTo(scene, CV_32F, 1.0 / 255.0);
  std::vector<cv::Mat> out;
  cv::RNG rng(1);
  for (int i = 0; i < n; ++i) {
    const double dx = 60.0 * std::sin(2 * M_PI * i / n), dy = 0.3 * std::cos(2 * M_PI * i / n);
    const double X = 700 - dx, Y = 500 - dy;
    const int ix = static_cast<int>(std::floor(X)), iy = static_cast<int>(std::floor(Y));
    const double fx = X - ix, fy = Y - iy;
    auto at = [&](int a, int b) { return scene(cv::Rect(ix + a, iy + b, 640, 480)); };
    cv::Mat f = (1 - fx) * (1 - fy) * at(0, 0) + fx * (1 - fy) * at(1, 0) +
                (1 - fx) * fy * at(0, 1) + fx * fy * at(1, 1);
    cv::Mat noise(f.size(), CV_32F);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, 0.01);
    cv::Mat f8;
    cv::Mat(f + noise).convertTo(f8, CV_8U, 255.0);
    out.push_back(f8);
  }
  return out;
}

void run(benchmark::State& state, const TrackerOptions& o) {
  static const std::vector<cv::Mat> seq = frames(128);
  auto tracker = make_translation_tracker(o);
  tracker->reset(seq[0]);
  size_t i = 1, lost = 0;
  for (auto _ : state) {
    const FrameTranslation r = tracker->track(seq[i]);
    lost += r.ok ? 0 : 1;
    benchmark::DoNotOptimize(r.dx);
    i = (i + 1) % seq.size();
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["lost"] = static_cast<double>(lost);
  state.counters["reinits"] = tracker->reinitialisations();
}

// Args: sampling, pyramid levels, max iterations per level.
void BM_TemplateSsd(benchmark::State& state) {
  TrackerOptions o;
  o.sampling = static_cast<int>(state.range(0));
  o.pyramid_levels = static_cast<int>(state.range(1));
  o.max_iterations = static_cast<int>(state.range(2));
  run(state, o);
}
void BM_TemplateZncc(benchmark::State& state) {
  TrackerOptions o;
  o.cost = TemplateCost::Zncc;
  o.sampling = static_cast<int>(state.range(0));
  run(state, o);
}
void BM_Klt(benchmark::State& state) {
  TrackerOptions o;
  o.method = TrackingMethod::Klt;
  o.klt_max_features = static_cast<int>(state.range(0));
  run(state, o);
}

BENCHMARK(BM_TemplateSsd)
    ->Args({1, 3, 30})->Args({2, 3, 30})->Args({2, 2, 30})->Args({2, 1, 30})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TemplateZncc)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
// The defaults of TrackerOptions, as the motion estimator runs them.
void BM_TemplateDefault(benchmark::State& state) { run(state, TrackerOptions{}); }
BENCHMARK(BM_TemplateDefault)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Klt)->Arg(100)->Arg(300)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one core, as the target says
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
