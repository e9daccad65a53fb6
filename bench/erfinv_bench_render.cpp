// The mock camera's image formation at the XiC's 1936x1216, the work behind its real-time
// targets: the long exposure (PSF render, noise, quantize; target <= 150 ms from the exposure
// end to publishing) and one tracking-stream frame (target <= 5 ms p99 from its exposure end),
// p50 / p99 over a capture's frames, split by stage, for the default tracking camera
// (second_camera, config/tracking_camera.yaml: 640x480 at 16 px/mm) and for a 640x480 ROI of the
// capture camera (pulse_train). Beside the noise, on the same images, its peers: the previous
// sampler (exact Boost PTRS draws below a mean of 1000, cv::RNG normals, then quantize) and the
// per-pixel std::poisson_distribution; beside the tracking frame's resampling (AffineResampler),
// cv::warpAffine.
//   erfinv_bench_render [N=10] [threads=0]
// The last line is JSON. Timings on a loaded machine are upper bounds (give `uptime`).
#include <boost/random/poisson_distribution.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "erfinv_stage/imaging/affine_resampler.hpp"
#include "erfinv_stage/imaging/camera_model.hpp"
#include "erfinv_stage/imaging/capture_renderer.hpp"
#include "erfinv_stage/imaging/scene.hpp"
#include "erfinv_stage/imaging/tracking_camera.hpp"

using namespace erfinv_stage;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The calling thread's CPU time: with threads = 1 all the work, without the time the machine's
// other load takes the core away (what a loaded run can say about an idle one).
double thread_cpu() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

struct Stats {
  double p50, p99, max, cpu_p50;  // wall (ms), and the thread's CPU time p50 (ms)
};

double percentile(std::vector<double>& v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * v.size()))];
}

template <class F>
Stats time_it(int n, F f) {
  std::vector<double> t, cpu;
  for (int i = 0; i < n; ++i) {
    const double t0 = now(), c0 = thread_cpu();
    f(i);
    cpu.push_back(thread_cpu() - c0);
    t.push_back(now() - t0);
  }
  return {percentile(t, 0.5) * 1e3, percentile(t, 0.99) * 1e3, percentile(t, 1.0) * 1e3,
          percentile(cpu, 0.5) * 1e3};
}

// Shot noise with a per-pixel sampler of the exact count, as apply_noise did before its normal
// branch: std::poisson_distribution, constructed per pixel.
template <class Sampler>
cv::Mat peer_poisson(const cv::Mat& b, double lambda, std::uint64_t seed, Sampler sample) {
  cv::Mat out = b.clone();
  cv::parallel_for_(cv::Range(0, out.rows), [&](const cv::Range& r) {
    for (int y = r.start; y < r.end; ++y) {
      std::mt19937_64 rng(derive_seed(seed, y));
      float* p = out.ptr<float>(y);
      for (int x = 0; x < out.cols; ++x) p[x] = p[x] > 0 ? sample(lambda * p[x], rng) / lambda : 0.f;
    }
  });
  return out;
}

double std_poisson(double mean, std::mt19937_64& rng) {
  return std::poisson_distribution<long long>(mean)(rng);
}

// The sampler apply_noise used before its counter-based normals (the peer of the stream's
// noise): per row, cv::RNG normals in bulk, the normal approximation at means >= 1000 and
// Boost's PTRS draw (std::mt19937_64) below. Sampled mode only.
void previous_noise(const cv::Mat& b, const NoiseModel& m, std::uint64_t seed, cv::Mat& out) {
  b.copyTo(out);  // reuses out's buffer when it fits
  cv::parallel_for_(cv::Range(0, out.rows), [&](const cv::Range& rows) {
    std::vector<float> z1(out.cols), z2(out.cols);
    for (int r = rows.start; r < rows.end; ++r) {
      const std::uint64_t row_seed = derive_seed(seed, r);
      cv::RNG normals(row_seed);
      normals.fill(cv::Mat(1, out.cols, CV_32F, z1.data()), cv::RNG::NORMAL, 0, 1);
      normals.fill(cv::Mat(1, out.cols, CV_32F, z2.data()), cv::RNG::NORMAL, 0, 1);
      std::optional<std::mt19937_64> rng;
      float* p = out.ptr<float>(r);
      for (int c = 0; c < out.cols; ++c) {
        const double mean = m.lambda * p[c];
        double count = 0;
        if (mean >= 1000.0) {
          count = std::max(0.0, std::nearbyint(mean + std::sqrt(mean) * z1[c]));
        } else if (mean > 0) {
          if (!rng) rng.emplace(derive_seed(row_seed, 1));
          count = static_cast<double>(boost::random::poisson_distribution<long long, double>(mean)(*rng));
        }
        p[c] = static_cast<float>(count / m.lambda + m.sigma * z2[c]);
      }
    }
  });
}

struct StreamFigures {
  std::size_t frames;
  Stats frame, render, noise, noise_quantize, quantize, previous;
};

// One capture's stream frames, whole (stream_frame) and stage by stage on the same frames.
StreamFigures time_stream(const CaptureRenderer& capture, const CaptureRenderSettings& s,
                          const SampledMotion& motion, const cv::Mat& scene) {
  const std::vector<double> times = capture.stream_times();
  const int n = static_cast<int>(times.size());
  StreamFigures f{times.size(), {}, {}, {}, {}, {}, {}};
  cv::Mat buffer;  // the nodelet's path: one reused buffer
  f.frame = time_it(n, [&](int k) { capture.stream_frame(k, times[k], -1.0, buffer); });
  std::vector<cv::Mat> blurred(n), noisy(n);
  if (s.tracking) {
    const TrackingRenderer tracking(scene, s.camera, *s.tracking, capture.x_ref());
    f.render = time_it(n, [&](int k) { blurred[k] = tracking.render_short(motion, times[k], s.stream_exposure); });
  } else {
    const ExposureRenderer renderer(scene, s.camera, capture.x_ref());
    f.render = time_it(n, [&](int k) { blurred[k] = renderer.render_short(motion, times[k], s.stream_exposure); });
  }
  const int bits = capture.stream_camera().bit_depth;
  // Every stage into a buffer already touched, as the stream's reused one (the first touch of
  // a fresh 1.2 MB image costs more in page faults than the noise itself).
  for (cv::Mat& m : noisy) m = cv::Mat::zeros(blurred[0].size(), CV_32FC1);
  f.noise = time_it(n, [&](int k) { apply_noise(blurred[k], s.stream_noise, k + 1, noisy[k]); });
  f.quantize = time_it(n, [&](int k) { quantize(noisy[k], bits, buffer); });
  f.noise_quantize = time_it(n, [&](int k) { apply_noise_quantized(blurred[k], s.stream_noise, k + 1, bits, buffer); });
  f.previous = time_it(n, [&](int k) {
    previous_noise(blurred[k], s.stream_noise, k + 1, noisy[k]);
    quantize(noisy[k], bits, buffer);
  });
  return f;
}

void print_stream(const char* name, const StreamFigures& f) {
  std::printf("stream frame %s (%zu frames): p50 %.2f ms, p99 %.2f ms (target 5), thread CPU p50 "
              "%.2f ms; stages p50: "
              "blur+view %.2f, noise %.2f, quantize %.2f, noise+quantize in one pass %.2f ms "
              "(previous sampler + quantize: %.2f ms)\n",
              name, f.frames, f.frame.p50, f.frame.p99, f.frame.cpu_p50, f.render.p50, f.noise.p50, f.quantize.p50,
              f.noise_quantize.p50, f.previous.p50);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h"))) {
    std::printf("usage: erfinv_bench_render [N=10] [threads=0 (OpenCV's default)]\n");
    return 0;
  }
  const int n = argc > 1 ? std::max(1, std::atoi(argv[1])) : 10;
  if (argc > 2) cv::setNumThreads(std::atoi(argv[2]));
  // 60 mm/s through the 0.1 s exposure: 6 mm, 48 px of blur at 8 px/mm, centred on x_eps = 80 mm.
  std::vector<double> t, x;
  for (int i = 0; i <= 1000; ++i) t.push_back(i * 1e-3), x.push_back(50.0 + 60.0 * i * 1e-3);
  const SampledMotion motion(t, x);
  CaptureRenderSettings s;  // the XiC, 12 bit, the nodelet's default noise
  const cv::Mat scene = generate_scene("texture", cv::Size(1936 + 400, 1216 + 200), 1);
  const CaptureRenderer full(scene, s, motion, 0.45, 0.55, 80.0, "bench");
  // second_camera (the default): the tracking camera of config/tracking_camera.yaml.
  CaptureRenderSettings st = s;
  st.tracking = TrackingCamera{};
  const CaptureRenderer tracking(scene, st, motion, 0.45, 0.55, 80.0, "bench");
  // pulse_train: a 640x480 ROI of the capture camera.
  CaptureRenderSettings sp = s;
  sp.camera.roi = cv::Rect((1936 - 640) / 2, (1216 - 480) / 2, 640, 480);
  const CaptureRenderer pulse(scene, sp, motion, 0.45, 0.55, 80.0, "bench");

  const Stats exposure = time_it(n, [&](int) { cv::Mat e = full.exposure(); });
  const StreamFigures tf = time_stream(tracking, st, motion, scene);
  const StreamFigures pf = time_stream(pulse, sp, motion, scene);
  // The tracking frame's resampling alone (footprint -> 640x480), against its peer cv::warpAffine
  // with OpenCV's pool (the process CPU above the wall time is the pool's share).
  const TrackingRenderer tr(scene, s.camera, *st.tracking, 80.0);
  cv::Mat fp(tr.footprint_size(), CV_32FC1);
  cv::randu(fp, 0.0, 1.0);
  const cv::Size roi = st.tracking->camera.effective_roi().size();
  const AffineResampler resampler(tr.footprint_map(), fp.size(), roi);
  cv::Mat warped;
  const auto process_cpu_ms = [](auto f, int calls) {  // per call, every thread of the process
    timespec a, b;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &a);
    for (int i = 0; i < calls; ++i) f(i);
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &b);
    return ((b.tv_sec - a.tv_sec) * 1e3 + (b.tv_nsec - a.tv_nsec) * 1e-6) / calls;
  };
  const auto resample_once = [&](int) { resampler.apply(fp, warped); };
  const auto warp_once = [&](int) {
    cv::warpAffine(fp, warped, cv::Mat(tr.footprint_map()), roi, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                   cv::BORDER_REPLICATE);
  };
  const Stats resample = time_it(10 * n, resample_once), warp_affine = time_it(10 * n, warp_once);
  const double resample_cpu = process_cpu_ms(resample_once, 10 * n), warp_cpu = process_cpu_ms(warp_once, 10 * n);
  const cv::Mat b = full.latent();
  const Stats noise = time_it(n, [&](int i) { cv::Mat e = apply_noise(b, s.noise, i); });
  const Stats noise_std = time_it(n, [&](int i) { cv::Mat e = peer_poisson(b, s.noise.lambda, i, std_poisson); });
  const Stats noise_previous = time_it(n, [&](int i) { cv::Mat e; previous_noise(b, s.noise, i, e); });
  std::printf("long exposure 1936x1216 (render + noise + quantize): p50 %.1f ms, max %.1f ms (target 150)\n",
              exposure.p50, exposure.max);
  print_stream("640x480 tracking camera (second_camera)", tf);
  print_stream("640x480 capture-camera ROI (pulse_train)", pf);
  std::printf("resample %dx%d -> %dx%d (%s): AffineResampler p50 %.3f ms (process CPU %.3f ms a call), "
              "cv::warpAffine with its pool p50 %.3f ms (process CPU %.3f ms a call)\n",
              fp.cols, fp.rows, roi.width, roi.height, resampler.separable() ? "separable" : "warpAffine strips",
              resample.p50, resample_cpu, warp_affine.p50, warp_cpu);
  std::printf("noise 1936x1216: %.1f ms p50 (previous sampler: %.1f ms; std::poisson_distribution "
              "per pixel, shot noise only: %.1f ms)\n", noise.p50, noise_previous.p50, noise_std.p50);
  std::printf("{\"sensor\":\"1936x1216\",\"threads\":%d,\"exposure_p50_ms\":%.2f,"
              "\"stream_640x480_p50_ms\":%.3f,\"stream_640x480_p99_ms\":%.3f,\"stream_640x480_cpu_p50_ms\":%.3f,"
              "\"stream_stages_p50_ms\":{\"blur_view\":%.3f,\"noise\":%.3f,\"quantize\":%.3f,"
              "\"noise_quantize\":%.3f,\"previous_noise_quantize\":%.3f},"
              "\"pulse_train_640x480_p50_ms\":%.3f,\"pulse_train_640x480_p99_ms\":%.3f,\"pulse_train_640x480_cpu_p50_ms\":%.3f,"
              "\"resample_p50_ms\":%.3f,\"warp_affine_p50_ms\":%.3f,"
              "\"noise_p50_ms\":%.2f,\"noise_previous_p50_ms\":%.2f,\"noise_std_poisson_p50_ms\":%.2f}\n",
              cv::getNumThreads(), exposure.p50, tf.frame.p50, tf.frame.p99, tf.frame.cpu_p50, tf.render.p50,
              tf.noise.p50, tf.quantize.p50, tf.noise_quantize.p50, tf.previous.p50, pf.frame.p50,
              pf.frame.p99, pf.frame.cpu_p50, resample.p50, warp_affine.p50, noise.p50, noise_previous.p50,
              noise_std.p50);
  return 0;
}
