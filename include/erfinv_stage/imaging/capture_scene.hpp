// The scene as one capture's cameras see it, fixed in the world for the whole capture: the
// capture camera's view (ExposureRenderer) and the tracking camera's (second_camera), both with
// the scene centre seen from carriage position x_ref (center_scene_on_exposure; else
// scene_center_x), and the capture's noise seed. x_ref is the plan's x_eps (CaptureRenderer), so
// it is known before the move: a stream frame can be rendered from the samples up to its own
// exposure end, while the move still runs, and equals the frame rendered after the move from the
// whole motion (render_short reads only the samples around its own exposure).
#pragma once

#include <opencv2/core.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "erfinv_stage/imaging/capture_render_settings.hpp"
#include "erfinv_stage/imaging/exposure_renderer.hpp"
#include "erfinv_stage/imaging/sampled_motion.hpp"
#include "erfinv_stage/imaging/tracking_camera.hpp"

namespace erfinv_stage {

// The stream's frame times: first + k / rate for k < count (s, on the motion's time base).
struct StreamGrid {
  double first = 0, period = 1;
  std::size_t count = 0;
  double time(std::size_t k) const { return first + static_cast<double>(k) * period; }
  // The same frames up to time `last` (s) only (count never grows).
  StreamGrid clipped(double last) const;
};

// The frames at stream_rate over the exposure [t_begin, t_end] +- stream_margin (stream_span
// window) or the whole motion (move), clipped to the motion [move_begin, move_end]; count 0 when
// the stream is disabled or the span is empty.
StreamGrid stream_grid(const CaptureRenderSettings& s, double move_begin, double move_end,
                       double t_begin, double t_end);

class CaptureScene {
 public:
  // Throws InvalidArgument on bad settings, a bad scene or a non-finite x_ref.
  CaptureScene(const cv::Mat& scene, const CaptureRenderSettings& settings, double x_ref,
               const std::string& capture_id);

  double x_ref() const { return x_ref_; }
  std::uint64_t seed() const { return seed_; }
  // The capture camera's renderer (long exposure, latent view, pulse_train frames).
  const ExposureRenderer& capture_view() const { return capture_; }
  // The camera the stream frames come from (the tracking camera, or the capture camera).
  const CameraModel& stream_camera() const;
  // Throws InvalidArgument when the stream camera's views over [t0, t1] of `motion` leave the scene.
  void check_views(const SampledMotion& motion, double t0, double t1) const;
  // Frame k of the stream centred at time t, `exposure` s long, rendered, noised (seed index
  // k + 1) and quantized in place into `out` (its buffer reused when it has the size).
  void stream_frame(const SampledMotion& motion, std::size_t k, double t, double exposure,
                    cv::Mat& out) const;

 private:
  CaptureRenderSettings s_;
  double x_ref_;
  ExposureRenderer capture_;
  std::optional<TrackingRenderer> tracking_;
  std::uint64_t seed_;
};

}  // namespace erfinv_stage
