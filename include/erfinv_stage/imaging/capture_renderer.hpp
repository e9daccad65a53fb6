// One capture of the mock camera: from the executed motion and the exposure's trigger times,
// what a camera on the carriage records and when (the mock camera nodelet publishes it):
//   the short-exposure stream  frames at stream_rate over the exposure window +- stream_margin
//                              (clipped to the move) or the whole move, each a stream_exposure
//                              exposure centred on its own time, noisy and quantized; seen by
//                              the tracking camera when the settings have one (second_camera,
//                              tracking_camera.hpp), else by the capture camera (pulse_train);
//   the long exposure          over [t_begin, t_end], rendered fast (B = K (x) L) or by direct
//                              integration, with the noise model, quantized to bit_depth;
//   the latent view            the sharp view at x_ref, noiseless and unquantized.
// x_ref, the view the scene, the exposure's PSF and the latent view are centred on, is the
// plan's x_eps, always: it is known from the plan before the move, so the stream frames before
// the exposure are rendered in the same world as the exposure (CaptureScene), and it is the
// centre every PSF of the stack uses (executed, measured: psf_from_samples at x_eps). A carriage
// that misses x_eps during the exposure (a fault) gives an off-centre PSF, as the executed and
// measured PSFs have, and the latent view is still the view at x_eps. Every noise draw depends
// only on the seed and the capture id (frame k of the stream: derive_seed(capture seed, k + 1),
// the exposure: index 0), so a capture renders the same way every time.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "erfinv_stage/imaging/capture_render_settings.hpp"
#include "erfinv_stage/imaging/capture_scene.hpp"
#include "erfinv_stage/imaging/sampled_motion.hpp"

namespace erfinv_stage {

class CaptureRenderer {
 public:
  // `motion`: the executed samples; [t_begin, t_end]: the exposure on their time base;
  // `x_eps`: the plan's exposure centre (mm), x_ref; `capture_id`: the trajectory id (seeds the noise).
  // Throws InvalidArgument when the exposure is empty, leaves the sampled motion, or its view
  // leaves the scene (saying by how much); nothing of such a capture should be published.
  CaptureRenderer(const cv::Mat& scene, const CaptureRenderSettings& settings,
                  SampledMotion motion, double t_begin, double t_end, double x_eps,
                  const std::string& capture_id);

  double t_begin() const { return t_begin_; }
  double t_end() const { return t_end_; }
  double x_ref() const { return scene_.x_ref(); }
  // The views, the seed and the stream frames, for any motion (the stream rendered mid-move).
  const CaptureScene& scene() const { return scene_; }
  std::pair<double, double> exposure_range() const { return {span_.x_lo, span_.x_hi}; }  // mm

  // The stream's frame grid over this motion and exposure (stream_grid).
  StreamGrid stream_grid() const;
  // Times of the stream frames (s, on the motion's time base), in order; empty when the stream
  // is disabled. Throws InvalidArgument when the stream's views leave the scene (the exposure
  // itself may still be rendered).
  std::vector<double> stream_times() const;
  // Frame k of the stream, centred at time t (from stream_times()), `exposure` s long (< 0:
  // stream_exposure), by the tracking camera when there is one: CV_32FC1 on [0, 1].
  cv::Mat stream_frame(std::size_t k, double t, double exposure = -1) const;
  // The same into `out`, rendered, noised and quantized in place in its buffer (reused when it
  // has the size): a stream of frames allocates nothing per frame.
  void stream_frame(std::size_t k, double t, double exposure, cv::Mat& out) const;
  // The camera the stream frames come from (the tracking camera, or the capture camera).
  const CameraModel& stream_camera() const;
  // Throws InvalidArgument when the stream camera's views over [t0, t1] leave the scene.
  void check_views(double t0, double t1) const;
  // The long exposure, noisy and quantized: CV_32FC1 on [0, 1].
  cv::Mat exposure() const;
  // The sharp view at x_ref: CV_32FC1.
  cv::Mat latent() const;

 private:
  struct Span {
    double x_lo, x_hi;  // carriage range over the exposure
  };
  static Span exposure_span(const SampledMotion& motion, double t_begin, double t_end);

  CaptureRenderSettings s_;
  SampledMotion motion_;
  double t_begin_, t_end_;
  Span span_;
  CaptureScene scene_;
};

}  // namespace erfinv_stage
