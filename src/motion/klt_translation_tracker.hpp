// The second tracking method: ViSP's vpKltOpencv (OpenCV pyramidal Lucas-Kanade) features,
// and a robust translation from their displacements: the component-wise median, then the mean
// of the features within klt_inlier_px of it (a one-point consensus, which is what RANSAC
// reduces to for a pure translation). Features are re-detected, with the offsets chained, when
// half of them are gone; a frame lost from the current features is tried from the reference.
#pragma once

#include <map>
#include <memory>
#include <vector>

#include "erfinv_stage/motion/translation_tracker.hpp"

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
  // Where the features are counted from: a frame, its feature positions by id, its offset.
  struct FeatureFrame {
    cv::Mat gray;
    std::vector<cv::Point2f> points;
    std::vector<long> ids;
    std::map<long, cv::Point2f> origin;
    double base_dx = 0, base_dy = 0;
  };

  // Detects features on `gray` into a new feature frame; false when too few.
  bool detect(const cv::Mat& gray, double base_dx, double base_dy);
  // Tracks `gray` from the KLT's current state against `origin_`; false (reason) if lost.
  bool measure(const cv::Mat& gray, FrameTranslation& out);
  // Restarts the KLT on a frame with known feature positions.
  void restart(const cv::Mat& gray, const std::vector<cv::Point2f>& points,
               const std::vector<long>& ids);

  TrackerOptions options_;
  std::unique_ptr<vpKltOpencv> klt_;
  FeatureFrame reference_;            // the sequence's reference
  std::map<long, cv::Point2f> origin_;  // current feature frame: id -> position
  double base_dx_ = 0, base_dy_ = 0;    // its offset against the reference
  size_t detected_ = 0;
  // The last frame tracked: the KLT goes on from it after a lost frame.
  cv::Mat last_gray_;
  std::vector<cv::Point2f> last_points_;
  std::vector<long> last_ids_;
  cv::Size size_;
  int reinitialisations_ = 0;
};

}  // namespace erfinv_stage
