#include "erfinv_stage/motion/motion_sequence.hpp"

#include <stdexcept>

namespace erfinv_stage {

MotionSequence::MotionSequence(const TrackerOptions& options)
    : options_(options), tracker_(make_translation_tracker(options)) {}

void MotionSequence::clear() {
  tracker_ = make_translation_tracker(options_);
  frames_.clear();
  has_reference_ = false;
  reference_error_.clear();
}

int MotionSequence::reinitialisations() const {
  return has_reference_ ? tracker_->reinitialisations() : 0;
}

void MotionSequence::add_frame(double t, const cv::Mat& image) {
  TrackedFrame f;
  f.t = t;
  if (!has_reference_) {
    try {
      tracker_->reset(image);
      has_reference_ = true;
      f.translation.ok = true;  // the reference: zero displacement by definition
      f.translation.score = 1.0;
    } catch (const std::exception& e) {
      reference_error_ = e.what();
      f.translation.reason = std::string("no reference: ") + e.what();
    }
  } else {
    f.translation = tracker_->track(image);
  }
  frames_.push_back(f);
}

MotionEstimate MotionSequence::estimate(const Trajectory& commanded, const ExposureWindow& window,
                                        const StreamGeometry& geometry,
                                        const MotionEstimateOptions& options,
                                        const Trajectory* plan) const {
  if (!has_reference_ && !frames_.empty()) {
    MotionEstimate e;
    e.frames = static_cast<int>(frames_.size());
    e.frames_lost = e.frames;
    e.status = MotionStatus::Textureless;
    e.reason = "no frame could be tracked: " + reference_error_;
    return e;
  }
  return estimate_motion(frames_, commanded, window, geometry, options, reinitialisations(), plan);
}

}  // namespace erfinv_stage
