// The main tracker: ViSP's inverse-compositional template tracker (SSD or ZNCC) with a pure
// translation warp, pyramidal for large motion. The warp W(x; p) = x + p maps a template pixel
// of the reference to the frame, so p is the content displacement (translation_tracker.hpp).
// Templates renewed along the sequence are kept as keyframes; a frame the current one loses is
// searched (phase correlation, then ViSP) against the reference and the latest keyframes, so
// frames out of order or after a jump are still measured against the reference.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "erfinv_stage/motion/translation_tracker.hpp"

class vpTemplateTracker;
class vpTemplateTrackerWarpTranslation;

namespace erfinv_stage {

class TemplateTranslationTracker : public TranslationTracker {
 public:
  explicit TemplateTranslationTracker(const TrackerOptions& options);
  ~TemplateTranslationTracker() override;

  void reset(const cv::Mat& reference) override;
  FrameTranslation track(const cv::Mat& frame) override;
  int reinitialisations() const override { return reinitialisations_; }
  const TrackerOptions& options() const override { return options_; }

  // The zone tracked in the current template frame (for display and tests).
  cv::Rect zone() const;

 private:
  // A frame the template was taken from, with its offset against the reference.
  struct Keyframe {
    std::unique_ptr<vpTemplateTrackerWarpTranslation> warp;
    std::unique_ptr<vpTemplateTracker> tracker;
    cv::Mat frame;     // grey
    cv::Mat templ;     // its zone, for the ZNCC check
    cv::Rect zone;
    double base_dx = 0, base_dy = 0;
  };
  static constexpr size_t kMaxKeyframes = 8;  // the reference and the 7 latest

  std::unique_ptr<Keyframe> make_keyframe(const cv::Mat& gray) const;
  // One registration from the initial local translation (px, py); false if lost.
  bool register_frame(Keyframe& k, const cv::Mat& gray, double px, double py, double& qx,
                      double& qy, double& score, std::string& reason) const;

  TrackerOptions options_;
  std::vector<std::unique_ptr<Keyframe>> keyframes_;  // [0] is the reference
  size_t current_ = 0;
  double last_px_ = 0, last_py_ = 0;  // last local translation against the current keyframe
  double vel_px_ = 0, vel_py_ = 0;    // last frame-to-frame motion, for the prediction
  int reinitialisations_ = 0;
};

}  // namespace erfinv_stage
