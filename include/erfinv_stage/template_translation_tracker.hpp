// The main tracker: ViSP's inverse-compositional template tracker (SSD or ZNCC) with a pure
// translation warp, pyramidal for large motion. The warp W(x; p) = x + p maps a template pixel
// of the reference to the frame, so p is the content displacement (translation_tracker.hpp).
#pragma once

#include <memory>

#include "erfinv_stage/translation_tracker.hpp"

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
  cv::Rect zone() const { return zone_; }

 private:
  void init_template(const cv::Mat& gray);
  // One registration from the initial local translation (px, py); false if lost.
  bool register_frame(const cv::Mat& gray, double px, double py, double& qx, double& qy,
                      double& score, std::string& reason);

  TrackerOptions options_;
  std::unique_ptr<vpTemplateTrackerWarpTranslation> warp_;
  std::unique_ptr<vpTemplateTracker> tracker_;
  cv::Mat template_frame_;  // grey frame the template was taken from
  cv::Mat template_;        // its zone, for the ZNCC check
  cv::Rect zone_;
  double base_dx_ = 0, base_dy_ = 0;  // offset of template_frame_ against the reference
  double last_px_ = 0, last_py_ = 0;  // last local translation
  double vel_px_ = 0, vel_py_ = 0;    // last frame-to-frame motion, for the prediction
  bool have_last_ = false;
  int reinitialisations_ = 0;
};

}  // namespace erfinv_stage
