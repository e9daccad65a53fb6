#include "erfinv_stage/imaging/capture_renderer.hpp"

#include <algorithm>
#include <cmath>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

CaptureRenderer::Span CaptureRenderer::exposure_span(const SampledMotion& motion, double t_begin,
                                                     double t_end) {
  require_finite("exposure start", t_begin);
  require_finite("exposure end", t_end);
  if (!(t_end > t_begin))
    throw InvalidArgument("exposure end - start", t_end - t_begin, "must be > 0 s");
  if (t_begin < motion.t_begin() - 1e-9 || t_end > motion.t_end() + 1e-9)
    throw InvalidArgument("exposure start (s after t = 0 of the executed samples)", t_begin,
                          "the exposure [" + number(t_begin) + ", " + number(t_end) +
                              "] s must lie within the executed samples [" +
                              number(motion.t_begin()) + ", " + number(motion.t_end()) + "] s");
  const auto [lo, hi] = motion.range(t_begin, t_end);
  return {lo, hi};
}

CaptureRenderer::CaptureRenderer(const cv::Mat& scene, const CaptureRenderSettings& settings,
                                 SampledMotion motion, double t_begin, double t_end, double x_eps,
                                 const std::string& capture_id)
    : s_(settings),
      motion_(std::move(motion)),
      t_begin_(t_begin),
      t_end_(t_end),
      span_(exposure_span(motion_, t_begin, t_end)),
      scene_(scene, s_, x_eps, capture_id) {
  scene_.capture_view().check_in_scene(span_.x_lo, span_.x_hi);  // nothing of an exposure off the scene
}

const CameraModel& CaptureRenderer::stream_camera() const { return scene_.stream_camera(); }

StreamGrid CaptureRenderer::stream_grid() const {
  return erfinv_stage::stream_grid(s_, motion_.t_begin(), motion_.t_end(), t_begin_, t_end_);
}

std::vector<double> CaptureRenderer::stream_times() const {
  const StreamGrid g = stream_grid();
  if (g.count == 0) return {};
  const double half = s_.stream_exposure / 2;
  check_views(g.time(0) - half, g.time(g.count - 1) + half);
  std::vector<double> times(g.count);
  for (std::size_t k = 0; k < g.count; ++k) times[k] = g.time(k);
  return times;
}

void CaptureRenderer::check_views(double t0, double t1) const { scene_.check_views(motion_, t0, t1); }

cv::Mat CaptureRenderer::stream_frame(std::size_t k, double t, double exposure) const {
  cv::Mat out;
  stream_frame(k, t, exposure, out);
  return out;
}

void CaptureRenderer::stream_frame(std::size_t k, double t, double exposure, cv::Mat& out) const {
  scene_.stream_frame(motion_, k, t, exposure < 0 ? s_.stream_exposure : exposure, out);
}

cv::Mat CaptureRenderer::exposure() const {
  const ExposureRenderer& view = scene_.capture_view();
  cv::Mat blurred =
      s_.render_mode == RenderMode::Fast
          ? view.render_fast(motion_, t_begin_, t_end_, x_ref())
          : view.render_reference(motion_, t_begin_, t_end_, s_.reference_max_step_px);
  apply_noise_quantized(blurred, s_.noise, derive_seed(scene_.seed(), 0), s_.camera.bit_depth, blurred);
  return blurred;
}

cv::Mat CaptureRenderer::latent() const { return scene_.capture_view().view(x_ref()); }

}  // namespace erfinv_stage
