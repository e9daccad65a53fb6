#include "erfinv_stage/experiment/simulation_experiment.hpp"

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <atomic>
#include <exception>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/exposure_profile.hpp"
#include "erfinv_stage/core/profile_factory.hpp"
#include "erfinv_stage/experiment/image_quality.hpp"
#include "erfinv_stage/imaging/noise_model.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "erfinv_stage/deconvolution/richardson_lucy.hpp"
#include "erfinv_stage/imaging/scene.hpp"

namespace erfinv_stage {
namespace {

const char* const kRegions[] = {"full", "interior"};
constexpr int kMinSide = 11;  // the SSIM window (image_quality.hpp)

// Quality of one restoration (or of the degraded input) over both regions.
struct RegionQuality {
  ImageQuality full;
  std::map<int, ImageQuality> interior;  // by border width
};

// One distinct simulation: the same kernel and noise give the same images, whichever table
// or profile asks (e.g. the linear profile does not depend on v_e), so it is computed once.
struct Case {
  cv::Mat kernel;
  double sigma = 0;
  std::set<int> borders;
  std::vector<RegionQuality> observed;                 // per image
  std::vector<std::vector<RegionQuality>> restored;    // per boundary, per image
};

std::string case_key(const cv::Mat& kernel, double sigma) {
  std::string key(reinterpret_cast<const char*>(&sigma), sizeof sigma);
  key.append(reinterpret_cast<const char*>(kernel.ptr()), kernel.total() * kernel.elemSize());
  return key;
}

cv::Mat clipped(const cv::Mat& m) {
  cv::Mat out;
  cv::min(cv::max(m, 0.0), 1.0, out);
  return out;
}

// One SSIM map serves both regions; the degraded input only needs its MSE.
RegionQuality measure(const cv::Mat& image, const cv::Mat& latent, const std::set<int>& borders,
                      bool with_ssim) {
  std::vector<cv::Rect> regions{cv::Rect(0, 0, latent.cols, latent.rows)};
  for (int b : borders) regions.emplace_back(b, 0, latent.cols - 2 * b, latent.rows);
  const std::vector<ImageQuality> q = image_quality(image, latent, regions, with_ssim);
  RegionQuality r;
  r.full = q[0];
  std::size_t k = 1;
  for (int b : borders) r.interior[b] = q[k++];
  return r;
}

// Runs fn(i) for i in [0, n) on `threads` workers; the first exception is rethrown.
template <typename Fn>
void parallel_items(int n, int threads, Fn fn) {
  std::atomic<int> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (int i; (i = next++) < n;) {
      try {
        fn(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next = n;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

// OpenCV's own thread pool is set to 1 while our workers run, and restored after.
class OpenCvThreads {
 public:
  explicit OpenCvThreads(int n) : saved_(cv::getNumThreads()) { cv::setNumThreads(n); }
  ~OpenCvThreads() { cv::setNumThreads(saved_); }

 private:
  int saved_;
};

}  // namespace

cv::Mat blur_symmetric(const cv::Mat& latent, const cv::Mat& psf) {
  validate_psf(psf);
  if (latent.empty() || latent.channels() != 1)
    throw InvalidArgument("latent image channels", latent.channels(),
                          "must be a non-empty single-channel image");
  // filter2D correlates: flipping the kernel (and its anchor) makes it the convolution.
  cv::Mat flipped;
  cv::flip(psf, flipped, -1);
  const cv::Point anchor(psf.cols - 1 - (psf.cols - 1) / 2, psf.rows - 1 - (psf.rows - 1) / 2);
  cv::Mat out;
  cv::filter2D(latent, out, CV_32F, flipped, anchor, 0, cv::BORDER_REFLECT);
  return out;
}

ExperimentResult run_experiment(const ExperimentConfig& config,
                                const std::vector<LatentImage>& images) {
  validate(config);
  if (images.empty()) throw InvalidArgument("image count", 0, "the experiment needs images");
  for (const auto& im : images) {
    validate_scene(im.image);
    if (im.image.cols < kMinSide || im.image.rows < kMinSide)
      throw InvalidArgument("image side", std::min(im.image.cols, im.image.rows),
                            "must be >= " + std::to_string(kMinSide) + " px (the SSIM window) in '" +
                                im.name + "'");
  }
  const int n_images = static_cast<int>(images.size());
  int min_cols = images[0].image.cols;
  for (const auto& im : images) min_cols = std::min(min_cols, im.image.cols);

  ExperimentResult result;
  result.config = config;
  for (const auto& im : images) result.image_names.push_back(im.name);

  // Profiles and kernels of every configuration; distinct simulations become cases.
  struct Planned {
    Configuration configuration;
    int border = 0;
    std::vector<ProfileOutcome> outcomes;
    std::vector<int> case_index;  // -1 when infeasible
  };
  std::vector<Planned> planned;
  std::vector<Case> cases;
  std::map<std::string, int> case_of;
  for (const Configuration& c : table_configurations(config)) {
    Planned p;
    p.configuration = c;
    std::vector<cv::Mat> kernels;
    for (const auto& name : config.profiles) {
      ProfileOutcome o;
      o.profile = name;
      try {
        ProfileSpec spec;
        spec.name = name;
        spec.tau = config.tau;
        spec.gamma = c.gamma;
        spec.entry_speed = c.entry_speed;
        const auto profile = make_profile(spec);
        const Psf psf = psf_from_profile(*profile, config.px_per_mm);
        if (psf.kernel.cols > min_cols)
          throw InvalidArgument("kernel width", psf.kernel.cols,
                                "must not exceed the narrowest image, " + number(min_cols) +
                                    " px");
        o.feasible = true;
        o.kernel_taps = psf.kernel.cols;
        o.delta = profile->delta();
        o.control_effort = profile->control_effort();
        p.border = std::max(p.border, (psf.kernel.cols - 1) / 2);
        kernels.push_back(psf.kernel);
      } catch (const std::exception& e) {
        o.reason = e.what();
        kernels.emplace_back();
      }
      p.outcomes.push_back(o);
    }
    if (min_cols - 2 * p.border < kMinSide) {
      for (auto& o : p.outcomes)
        if (o.feasible) {
          o.feasible = false;
          o.reason = "the interior (image less " + std::to_string(p.border) +
                     " px at each side) of the narrowest image, " + std::to_string(min_cols) +
                     " px, is narrower than the " + std::to_string(kMinSide) +
                     " px SSIM window";
        }
    }
    for (std::size_t k = 0; k < kernels.size(); ++k) {
      if (!p.outcomes[k].feasible) {
        p.case_index.push_back(-1);
        continue;
      }
      const std::string key = case_key(kernels[k], c.sigma);
      auto it = case_of.find(key);
      if (it == case_of.end()) {
        Case cs;
        cs.kernel = kernels[k];
        cs.sigma = c.sigma;
        cases.push_back(cs);
        it = case_of.emplace(key, static_cast<int>(cases.size()) - 1).first;
      }
      cases[it->second].borders.insert(p.border);
      p.case_index.push_back(it->second);
    }
    planned.push_back(std::move(p));
  }

  std::vector<RlBoundary> boundaries;
  for (const auto& b : config.boundaries) boundaries.push_back(parse_rl_boundary(b));
  for (auto& cs : cases) {
    cs.observed.resize(n_images);
    cs.restored.assign(boundaries.size(), std::vector<RegionQuality>(n_images));
  }

  // The work: every (case, image), each writing only its own slots.
  const int threads =
      config.threads > 0 ? config.threads : std::max(1u, std::thread::hardware_concurrency());
  const int n_items = static_cast<int>(cases.size()) * n_images;
  {
    OpenCvThreads single(threads > 1 ? 1 : cv::getNumThreads());
    parallel_items(n_items, threads, [&](int item) {
      Case& cs = cases[item / n_images];
      const int i = item % n_images;
      const cv::Mat& latent = images[i].image;
      NoiseModel noise;
      noise.lambda = config.lambda;
      noise.sigma = cs.sigma;
      noise.mode = NoiseMode::AlphaSampling;  // eq. 5, alpha drawn per pixel
      const cv::Mat observed =
          clipped(apply_noise(blur_symmetric(latent, cs.kernel), noise,
                              derive_seed(config.seed, static_cast<std::uint64_t>(i))));
      cs.observed[i] = measure(observed, latent, cs.borders, false);
      for (std::size_t b = 0; b < boundaries.size(); ++b) {
        RlOptions rl;
        rl.iterations = config.iterations;
        rl.boundary = boundaries[b];
        // 0: leave OpenCV's thread count alone; it is 1 while the workers run (the
        // experiment parallelises over images, and setNumThreads is process-wide).
        rl.threads = 0;
        const RlResult restored = richardson_lucy(observed, cs.kernel, rl);
        cs.restored[b][i] = measure(clipped(restored.image), latent, cs.borders, true);
      }
    });
  }
  result.restorations = n_items * static_cast<int>(boundaries.size());

  // Assemble the rows: configuration, boundary, region.
  for (const Planned& p : planned) {
    for (std::size_t b = 0; b < boundaries.size(); ++b) {
      for (const char* region : kRegions) {
        const bool interior = std::string(region) == "interior";
        ConfigurationResult row;
        row.configuration = p.configuration;
        row.boundary = config.boundaries[b];
        row.region = region;
        row.border_px = interior ? p.border : 0;
        for (std::size_t k = 0; k < p.outcomes.size(); ++k) {
          ProfileOutcome o = p.outcomes[k];
          if (o.feasible) {
            const Case& cs = cases[p.case_index[k]];
            for (int i = 0; i < n_images; ++i) {
              const RegionQuality& r = cs.restored[b][i];
              const ImageQuality& q = interior ? r.interior.at(p.border) : r.full;
              o.mse.push_back(q.mse);
              o.psnr.push_back(q.psnr);
              o.ssim.push_back(q.ssim);
              const RegionQuality& in = cs.observed[i];
              o.observed_mse.push_back(interior ? in.interior.at(p.border).mse : in.full.mse);
            }
          }
          row.profiles.push_back(std::move(o));
        }
        if (n_images >= 2)
          for (std::size_t a = 0; a < row.profiles.size(); ++a)
            for (std::size_t c = a + 1; c < row.profiles.size(); ++c)
              if (row.profiles[a].feasible && row.profiles[c].feasible)
                row.tests.push_back({row.profiles[a].profile, row.profiles[c].profile,
                                     paired_t_test(row.profiles[a].mse, row.profiles[c].mse)});
        result.rows.push_back(std::move(row));
      }
    }
  }
  return result;
}

}  // namespace erfinv_stage
