// Image-plane translation of a frame sequence against a reference frame (ViSP).
//
// Convention (as the erfinv_track tool prints it): dx, dy are the displacement of the image
// CONTENT in pixels: a scene point at (u, v) in the reference appears at (u + dx, v + dy) in
// the frame. A camera moving along its +u axis sees the content move towards -u.
//
// A tracker is fed the frames of one sequence in time order. It predicts each frame from the
// previous one, re-initialises its template on the current frame (chaining the offsets)
// before the template leaves the sensor, and reports frames it could not track.
#pragma once

#include <opencv2/core.hpp>

#include <memory>
#include <string>

namespace erfinv_stage {

enum class TrackingMethod { Template, Klt };
std::string to_string(TrackingMethod method);
// "template" or "klt"; throws InvalidArgument naming the accepted values.
TrackingMethod tracking_method_from_string(const std::string& name);

enum class TemplateCost { Ssd, Zncc };

struct TrackerOptions {
  TrackingMethod method = TrackingMethod::Template;
  TemplateCost cost = TemplateCost::Ssd;
  // Template: the tracked zone, centred in the reference; clipped to the image minus `margin`.
  int template_width = 320;   // px
  int template_height = 240;  // px
  int margin = 8;             // px kept free at the image border
  int pyramid_levels = 3;     // 1 = no pyramid; each level halves the image
  // Use one template pixel in `sampling` along each axis: ViSP's cost is per pixel, and 2 keeps
  // the error far below 0.05 px at 2.5x the speed (bench/erfinv_bench_track.cpp).
  int sampling = 2;
  int max_iterations = 30;
  // A frame whose best ZNCC against the template is below this is lost (not used).
  double min_zncc = 0.8;
  // The reference's texture (RMS gradient, grey levels per px on a 0..255 scale) below which
  // the scene is too flat to track.
  double min_texture = 2.0;
  // Re-initialise when the tracked zone comes closer than this to the border, px.
  int reinit_border = 4;
  // KLT: features, window and pyramid (OpenCV's pyramidal Lucas-Kanade through ViSP).
  int klt_max_features = 300;
  int klt_window = 15;
  int klt_pyramid_levels = 4;
  double klt_quality = 0.01;
  double klt_min_distance = 8.0;
  int klt_min_features = 12;      // fewer inliers than this: lost / re-detect
  double klt_inlier_px = 0.5;     // inlier band around the median translation
};

struct FrameTranslation {
  double dx = 0, dy = 0;  // px, content displacement relative to the reference
  bool ok = false;
  double score = 0;       // ZNCC (template) or inlier ratio (KLT), 0..1
  int features = 0;       // KLT inliers (0 for the template tracker)
  bool reinitialised = false;  // the template / feature set was renewed on this frame
  std::string reason;     // why ok is false
};

class TranslationTracker {
 public:
  virtual ~TranslationTracker() = default;
  // Starts a sequence. Throws InvalidArgument for an empty image, and std::runtime_error
  // (message "textureless ...") when the reference cannot be tracked.
  virtual void reset(const cv::Mat& reference) = 0;
  // The next frame of the sequence (same size as the reference). Never throws for a lost
  // frame: returns ok = false with the reason.
  virtual FrameTranslation track(const cv::Mat& frame) = 0;
  virtual int reinitialisations() const = 0;
  virtual const TrackerOptions& options() const = 0;
};

std::unique_ptr<TranslationTracker> make_translation_tracker(const TrackerOptions& options);

}  // namespace erfinv_stage
