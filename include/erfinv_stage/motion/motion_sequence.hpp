// One exposure's frame stream, tracked as it arrives: the first textured frame is the
// reference, every later frame is tracked against it (translation_tracker.hpp), and at the end
// the sequence is turned into a motion estimate (motion_estimate.hpp).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "erfinv_stage/motion/motion_estimate.hpp"
#include "erfinv_stage/motion/translation_tracker.hpp"

namespace erfinv_stage {

class MotionSequence {
 public:
  // Throws InvalidArgument for bad tracker options.
  explicit MotionSequence(const TrackerOptions& options);

  // Frames must come in time order; t on the commanded trajectory's time base (s). A frame
  // that cannot be the reference (textureless) is recorded as lost and the next is tried.
  void add_frame(double t, const cv::Mat& image);
  void clear();

  const std::vector<TrackedFrame>& frames() const { return frames_; }
  bool has_reference() const { return has_reference_; }
  int reinitialisations() const;

  // Textureless when no frame could be the reference; otherwise estimate_motion.
  MotionEstimate estimate(const Trajectory& commanded, const ExposureWindow& window,
                          const StreamGeometry& geometry,
                          const MotionEstimateOptions& options = {},
                          const Trajectory* plan = nullptr) const;  // fit_motion's plan

 private:
  TrackerOptions options_;
  std::unique_ptr<TranslationTracker> tracker_;
  std::vector<TrackedFrame> frames_;
  bool has_reference_ = false;
  std::string reference_error_;
};

}  // namespace erfinv_stage
