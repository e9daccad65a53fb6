#include "erfinv_stage/imaging/capture_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "erfinv_stage/core/enum_names.hpp"
#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {
namespace {

constexpr EnumName<RenderMode> kRenderModes[] = {{RenderMode::Fast, "fast"},
                                                {RenderMode::Reference, "reference"}};
constexpr EnumName<StreamSpan> kStreamSpans[] = {{StreamSpan::Window, "window"},
                                                {StreamSpan::Move, "move"}};

const CaptureRenderSettings& validated(const CaptureRenderSettings& s) {
  s.validate();
  return s;
}

}  // namespace

std::string to_string(RenderMode mode) { return name_of(kRenderModes, mode); }
RenderMode render_mode_from_string(const std::string& name) {
  return value_of(kRenderModes, "render_mode", name);
}
std::string to_string(StreamSpan span) { return name_of(kStreamSpans, span); }
StreamSpan stream_span_from_string(const std::string& name) {
  return value_of(kStreamSpans, "stream_span", name);
}

void CaptureRenderSettings::validate() const {
  camera.validate();
  require_finite("scene_center_x", scene_center_x);
  noise.validate();
  stream_noise.validate();
  require_in_range("reference_max_step_px", reference_max_step_px, 1e-4, 1.0);
  require_in_range("stream_rate", stream_rate, 0.1, 10000.0);
  require_in_range("stream_exposure", stream_exposure, 0.0, 1.0);
  if (stream_exposure > 1.0 / stream_rate)
    throw InvalidArgument("stream_exposure", stream_exposure,
                          "must be <= 1 / stream_rate = " + number(1.0 / stream_rate) + " s");
  require_in_range("stream_margin", stream_margin, 0.0, 100.0);
  if (tracking) tracking->validate();
}

CaptureRenderer::Span CaptureRenderer::exposure_span(const SampledMotion& motion, double t_begin,
                                                     double t_end, double x_eps) {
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
  const double ref = (x_eps >= lo && x_eps <= hi) ? x_eps : motion.position(0.5 * (t_begin + t_end));
  return {lo, hi, ref};
}

CaptureRenderer::CaptureRenderer(const cv::Mat& scene, const CaptureRenderSettings& settings,
                                 SampledMotion motion, double t_begin, double t_end, double x_eps,
                                 const std::string& capture_id)
    : s_(validated(settings)),
      motion_(std::move(motion)),
      t_begin_(t_begin),
      t_end_(t_end),
      span_(exposure_span(motion_, t_begin, t_end, x_eps)),
      renderer_(scene, s_.camera, s_.center_scene_on_exposure ? span_.x_ref : s_.scene_center_x),
      seed_(derive_seed(s_.seed, std::hash<std::string>()(capture_id))) {
  renderer_.check_in_scene(span_.x_lo, span_.x_hi);  // nothing of an exposure off the scene
  if (s_.tracking)
    tracking_.emplace(scene, s_.camera, *s_.tracking, renderer_.scene_center_x_mm());
}

const CameraModel& CaptureRenderer::stream_camera() const {
  return tracking_ ? tracking_->tracking().camera : s_.camera;
}

std::vector<double> CaptureRenderer::stream_times() const {
  if (!s_.stream_enabled) return {};
  double a = motion_.t_begin(), b = motion_.t_end();
  if (s_.stream_span == StreamSpan::Window) {
    a = std::max(a, t_begin_ - s_.stream_margin);
    b = std::min(b, t_end_ + s_.stream_margin);
  }
  const double half = s_.stream_exposure / 2;
  check_views(a - half, b + half);
  const double period = 1.0 / s_.stream_rate;
  const auto n = static_cast<std::size_t>(std::floor((b - a) / period + 1e-9)) + 1;
  std::vector<double> times(n);
  for (std::size_t k = 0; k < n; ++k) times[k] = a + k * period;
  return times;
}

void CaptureRenderer::check_views(double t0, double t1) const {
  const auto [lo, hi] = motion_.range(t0, t1);
  if (tracking_)
    tracking_->check_in_scene(lo, hi);
  else
    renderer_.check_in_scene(lo, hi);
}

cv::Mat CaptureRenderer::stream_frame(std::size_t k, double t, double exposure) const {
  cv::Mat out;
  stream_frame(k, t, exposure, out);
  return out;
}

void CaptureRenderer::stream_frame(std::size_t k, double t, double exposure, cv::Mat& out) const {
  const double e = exposure < 0 ? s_.stream_exposure : exposure;
  if (tracking_)
    tracking_->render_short(motion_, t, e, out);
  else
    renderer_.render_short(motion_, t, e, out);
  apply_noise_quantized(out, s_.stream_noise, derive_seed(seed_, k + 1), stream_camera().bit_depth, out);
}

cv::Mat CaptureRenderer::exposure() const {
  cv::Mat blurred =
      s_.render_mode == RenderMode::Fast
          ? renderer_.render_fast(motion_, t_begin_, t_end_, span_.x_ref)
          : renderer_.render_reference(motion_, t_begin_, t_end_, s_.reference_max_step_px);
  apply_noise_quantized(blurred, s_.noise, derive_seed(seed_, 0), s_.camera.bit_depth, blurred);
  return blurred;
}

cv::Mat CaptureRenderer::latent() const { return renderer_.view(span_.x_ref); }

}  // namespace erfinv_stage
