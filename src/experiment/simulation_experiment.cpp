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
#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/design/recommendation.hpp"
#include "erfinv_stage/design/restoration_error.hpp"
#include "erfinv_stage/experiment/rank_correlation.hpp"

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
  std::set<int> boundaries;  // RL boundaries (indices) the case is restored with
  std::vector<RegionQuality> observed;                 // per image
  std::vector<std::vector<RegionQuality>> restored;    // per boundary, per image
};

std::string case_key(const cv::Mat& kernel, double sigma) {
  std::string key(reinterpret_cast<const char*>(&sigma), sizeof sigma);
  key.append(reinterpret_cast<const char*>(kernel.ptr()), kernel.total() * kernel.elemSize());
  return key;
}

std::vector<cv::Mat> latents(const std::vector<LatentImage>& images) {
  std::vector<cv::Mat> out;
  for (const auto& im : images) out.push_back(im.image);
  return out;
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

  result.scene = config.scene_from_images ? fit_scene_statistics(latents(images)) : config.scene;
  int min_rows = images[0].image.rows;
  for (const auto& im : images) min_rows = std::min(min_rows, im.image.rows);
  std::vector<RlBoundary> boundaries;
  for (const auto& b : config.boundaries) boundaries.push_back(parse_rl_boundary(b));
  const std::size_t n_bounds = boundaries.size();
  const bool designs =
      std::find(config.profiles.begin(), config.profiles.end(), "optimal") != config.profiles.end() ||
      std::find(config.profiles.begin(), config.profiles.end(), "recommend") != config.profiles.end();

  // Profiles and kernels of every configuration, per RL boundary (the designed profiles depend
  // on it); distinct simulations become cases.
  struct Planned {
    Configuration configuration;
    int border = 0;
    std::vector<std::vector<ProfileOutcome>> outcomes;  // [boundary][profile]
    std::vector<std::vector<int>> case_index;           // [boundary][profile], -1 = infeasible
    std::vector<std::vector<ErrorPrediction>> predicted;  // [boundary][profile]
  };
  std::vector<Planned> planned;
  std::vector<Case> cases;
  std::map<std::string, int> case_of;
  for (const Configuration& c : table_configurations(config)) {
    Planned p;
    p.configuration = c;
    CaptureRequest capture;  // Table I: x0 0, x_eps 60, xf 120 mm
    capture.profile.tau = config.tau;
    capture.profile.gamma = c.gamma;
    capture.profile.entry_speed = c.entry_speed;
    capture.limits = config.limits;
    std::vector<RestorationErrorPredictor> predictors;
    std::vector<Recommendation> recommendations;
    for (RlBoundary b : boundaries) {
      RestorationModel m;
      m.scene = result.scene;
      m.lambda = config.lambda;
      m.sigma = c.sigma;
      m.frame = cv::Size(min_cols, min_rows);
      m.iterations = config.iterations;
      m.boundary = b;
      m.predictor = config.predictor;
      predictors.emplace_back(m);
      if (designs) {
        RecommendationRequest r;
        r.capture = capture;
        r.px_per_mm = config.px_per_mm;
        r.model = m;
        recommendations.push_back(recommend(r));
      }
    }
    // The window of a profile for boundary b, or the reason it has none.
    auto window = [&](const std::string& name, std::size_t b, ProfileOutcome& o)
        -> std::shared_ptr<const ExposureProfile> {
      if (name == "optimal" || name == "recommend") {
        const Recommendation& r = recommendations[b];
        const Candidate* chosen = nullptr;
        if (name == "recommend") {
          if (r.pick < 0) throw InvalidArgument("profile", "'recommend'", r.reason);
          chosen = &r.candidates[r.pick];
          o.reason = "picked " + r.reason;
        } else {
          for (const auto& cand : r.candidates)
            if (cand.profile == "optimal") chosen = &cand;
          if (!chosen->feasible) throw std::runtime_error(chosen->reason);
        }
        return chosen->window;
      }
      capture.profile.name = name;
      return plan_capture(capture).profile;
    };
    std::vector<std::vector<cv::Mat>> kernels(n_bounds);
    p.outcomes.resize(n_bounds);
    p.predicted.resize(n_bounds);
    for (const auto& name : config.profiles) {
      const bool per_boundary = name == "optimal" || name == "recommend";
      for (std::size_t b = 0; b < n_bounds; ++b) {
        ProfileOutcome o;
        o.profile = name;
        cv::Mat kernel;
        if (!per_boundary && b > 0) {  // the same window for every boundary
          o = p.outcomes[0].back();
          kernel = kernels[0].back();
        } else {
          try {
            const auto profile = window(name, b, o);
            const Psf psf = psf_from_profile(*profile, config.px_per_mm);
            if (psf.kernel.cols > min_cols)
              throw InvalidArgument("kernel width", psf.kernel.cols,
                                    "must not exceed the narrowest image, " + number(min_cols) +
                                        " px");
            o.feasible = true;
            o.kernel_taps = psf.kernel.cols;
            o.delta = profile->delta();
            o.control_effort = profile->control_effort();
            kernel = psf.kernel;
          } catch (const std::exception& e) {
            o.feasible = false;
            o.reason = e.what();
          }
        }
        if (o.feasible) p.border = std::max(p.border, (kernel.cols - 1) / 2);
        p.outcomes[b].push_back(o);
        kernels[b].push_back(kernel);
      }
    }
    if (min_cols - 2 * p.border < kMinSide) {
      for (auto& per_b : p.outcomes)
        for (auto& o : per_b)
          if (o.feasible) {
            o.feasible = false;
            o.reason = "the interior (image less " + std::to_string(p.border) +
                       " px at each side) of the narrowest image, " + std::to_string(min_cols) +
                       " px, is narrower than the " + std::to_string(kMinSide) +
                       " px SSIM window";
          }
    }
    // Predictions, with the row's interior (its widest kernel's half-length dropped).
    for (std::size_t b = 0; b < n_bounds; ++b)
      for (std::size_t k = 0; k < kernels[b].size(); ++k)
        p.predicted[b].push_back(p.outcomes[b][k].feasible
                                     ? predictors[b].predict(kernels[b][k], p.border)
                                     : ErrorPrediction{});
    p.case_index.assign(n_bounds, {});
    for (std::size_t b = 0; b < n_bounds; ++b) {
      for (std::size_t k = 0; k < kernels[b].size(); ++k) {
        if (!p.outcomes[b][k].feasible) {
          p.case_index[b].push_back(-1);
          continue;
        }
        const std::string key = case_key(kernels[b][k], c.sigma);
        auto it = case_of.find(key);
        if (it == case_of.end()) {
          Case cs;
          cs.kernel = kernels[b][k];
          cs.sigma = c.sigma;
          cases.push_back(cs);
          it = case_of.emplace(key, static_cast<int>(cases.size()) - 1).first;
        }
        cases[it->second].borders.insert(p.border);
        cases[it->second].boundaries.insert(static_cast<int>(b));
        p.case_index[b].push_back(it->second);
      }
    }
    planned.push_back(std::move(p));
  }

  for (auto& cs : cases) {
    cs.observed.resize(n_images);
    cs.restored.assign(n_bounds, std::vector<RegionQuality>(n_images));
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
        if (!cs.boundaries.count(static_cast<int>(b))) continue;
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
  result.restorations = 0;
  for (const Case& cs : cases) result.restorations += n_images * static_cast<int>(cs.boundaries.size());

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
        for (std::size_t k = 0; k < p.outcomes[b].size(); ++k) {
          ProfileOutcome o = p.outcomes[b][k];
          if (o.feasible) {
            o.predicted_mse = interior ? p.predicted[b][k].interior : p.predicted[b][k].mse;
            const Case& cs = cases[p.case_index[b][k]];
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
  for (const auto& boundary : config.boundaries)
    for (const char* region : kRegions) {
      PredictorAgreement a;
      a.boundary = boundary;
      a.region = region;
      std::vector<double> predicted, measured;
      for (const auto& row : result.rows)
        if (row.boundary == boundary && row.region == region)
          for (const auto& o : row.profiles)
            if (o.feasible && o.profile != "recommend" && !o.mse.empty()) {
              predicted.push_back(o.predicted_mse);
              measured.push_back(summarize(o.mse).mean);
            }
      a.n = predicted.size();
      try {
        a.spearman = spearman_rank_correlation(predicted, measured);
      } catch (const InvalidArgument&) {  // too few rows, or no order: left NaN
      }
      result.agreement.push_back(a);
    }
  return result;
}

}  // namespace erfinv_stage
