#include "erfinv_stage/imaging/capture_scene.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/imaging/noise_model.hpp"

namespace erfinv_stage {
namespace {

std::size_t frames_between(double a, double b, double period) {
  if (!(b >= a)) return 0;
  return static_cast<std::size_t>(std::floor((b - a) / period + 1e-9)) + 1;
}

double validated_x_ref(const CaptureRenderSettings& s, double x_ref) {
  s.validate();
  require_finite("x_ref (the plan's x_eps)", x_ref);
  return x_ref;
}

}  // namespace

StreamGrid StreamGrid::clipped(double last) const {
  StreamGrid g = *this;
  g.count = std::min(count, frames_between(first, last, period));
  return g;
}

StreamGrid stream_grid(const CaptureRenderSettings& s, double move_begin, double move_end,
                       double t_begin, double t_end) {
  StreamGrid g;
  g.period = 1.0 / s.stream_rate;
  if (!s.stream_enabled) return g;
  double a = move_begin, b = move_end;
  if (s.stream_span == StreamSpan::Window) {
    a = std::max(a, t_begin - s.stream_margin);
    b = std::min(b, t_end + s.stream_margin);
  }
  g.first = a;
  g.count = frames_between(a, b, g.period);
  return g;
}

CaptureScene::CaptureScene(const cv::Mat& scene, const CaptureRenderSettings& settings, double x_ref,
                           const std::string& capture_id)
    : s_(settings),
      x_ref_(validated_x_ref(settings, x_ref)),
      capture_(scene, s_.camera, s_.center_scene_on_exposure ? x_ref_ : s_.scene_center_x),
      seed_(derive_seed(s_.seed, std::hash<std::string>()(capture_id))) {
  if (s_.tracking) tracking_.emplace(scene, s_.camera, *s_.tracking, capture_.scene_center_x_mm());
}

const CameraModel& CaptureScene::stream_camera() const {
  return tracking_ ? tracking_->tracking().camera : s_.camera;
}

void CaptureScene::check_views(const SampledMotion& motion, double t0, double t1) const {
  const auto [lo, hi] = motion.range(t0, t1);
  if (tracking_)
    tracking_->check_in_scene(lo, hi);
  else
    capture_.check_in_scene(lo, hi);
}

void CaptureScene::stream_frame(const SampledMotion& motion, std::size_t k, double t, double exposure,
                                cv::Mat& out) const {
  if (tracking_)
    tracking_->render_short(motion, t, exposure, out);
  else
    capture_.render_short(motion, t, exposure, out);
  // On this thread alone: the mock camera's stream worker may run at real-time priority.
  apply_noise_quantized(out, s_.stream_noise, derive_seed(seed_, k + 1), stream_camera().bit_depth, out, false);
}

}  // namespace erfinv_stage
