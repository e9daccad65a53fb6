// The second tracking method: ViSP's vpKltOpencv (OpenCV pyramidal Lucas-Kanade) features,
// and a robust translation from their displacements: the component-wise median, then the mean
// of the features within klt_inlier_px of it (a one-point consensus, which is what RANSAC
// reduces to for a pure translation).
#pragma once

#include <map>
#include <memory>
#include <vector>

#include "erfinv_stage/translation_tracker.hpp"

class vpKltOpencv;

namespace erfinv_stage {

class KltTranslationTracker : public TranslationTracker {
 public:
  explicit KltTranslationTracker(const TrackerOptions& options);
  ~KltTranslationTracker() override;

  void reset(const cv::Mat& reference) override;
  FrameTranslation track(const cv::Mat& frame) override;
  int reinitialisations() const override { return reinitialisations_; }
  const TrackerOptions& options() const override { return options_; }

 private:
  // Detects features on `gray` and takes it as the new feature frame; false when too few.
  bool detect(const cv::Mat& gray);
  // After a lost frame, track on from the last good one.
  void restore_last_good();
  void remember_good(const cv::Mat& gray);

  TrackerOptions options_;
  std::unique_ptr<vpKltOpencv> klt_;
  std::map<long, cv::Point2f> origin_;  // feature id -> position in the feature frame
  cv::Mat last_gray_;                  // last frame tracked, and its features
  std::vector<cv::Point2f> last_points_;
  std::vector<long> last_ids_;
  cv::Size size_;
  size_t detected_ = 0;
  double base_dx_ = 0, base_dy_ = 0;  // offset of the feature frame against the reference
  int reinitialisations_ = 0;
};

}  // namespace erfinv_stage
