#include "klt_translation_tracker.hpp"

#include <visp3/klt/vpKltOpencv.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "erfinv_stage/core/errors.hpp"
#include "tracking_image.hpp"

namespace erfinv_stage {

namespace {

double median(std::vector<double> v) {
  const auto mid = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2) return *mid;
  const double hi = *mid;
  return 0.5 * (hi + *std::max_element(v.begin(), mid));
}

}  // namespace

KltTranslationTracker::KltTranslationTracker(const TrackerOptions& options) : options_(options) {
  require_in_range("tracker.klt_max_features", options.klt_max_features, 4, 10000);
  require_in_range("tracker.klt_window", options.klt_window, 3, 101);
  require_in_range("tracker.klt_pyramid_levels", options.klt_pyramid_levels, 0, 8);
  require_in_range("tracker.klt_quality", options.klt_quality, 1e-6, 1.0);
  require_non_negative("tracker.klt_min_distance", options.klt_min_distance);
  require_in_range("tracker.klt_min_features", options.klt_min_features, 3,
                   options.klt_max_features);
  require_positive("tracker.klt_inlier_px", options.klt_inlier_px);
  require_non_negative("tracker.min_texture", options.min_texture);
}

KltTranslationTracker::~KltTranslationTracker() = default;

void KltTranslationTracker::restart(const cv::Mat& gray, const std::vector<cv::Point2f>& points,
                                    const std::vector<long>& ids) {
  klt_->initTracking(gray, points, ids);
}

bool KltTranslationTracker::detect(const cv::Mat& gray, double base_dx, double base_dy) {
  auto klt = std::make_unique<vpKltOpencv>();
  klt->setMaxFeatures(options_.klt_max_features);
  klt->setWindowSize(options_.klt_window);
  klt->setQuality(options_.klt_quality);
  klt->setMinDistance(options_.klt_min_distance);
  klt->setHarrisFreeParameter(0.04);
  klt->setBlockSize(9);
  klt->setUseHarris(1);
  klt->setPyramidLevels(options_.klt_pyramid_levels);
  // Features near the border leave the sensor first; detect them away from it.
  const int m = std::max(options_.margin, options_.klt_window);
  if (gray.cols <= 2 * m || gray.rows <= 2 * m) return false;
  cv::Mat mask = cv::Mat::zeros(gray.size(), CV_8U);
  mask(cv::Rect(m, m, gray.cols - 2 * m, gray.rows - 2 * m)).setTo(255);
  klt->initTracking(gray, mask);
  if (klt->getNbFeatures() < options_.klt_min_features) return false;
  std::map<long, cv::Point2f> origin;
  for (int i = 0; i < klt->getNbFeatures(); ++i) {
    long id;
    float x, y;
    klt->getFeature(i, id, x, y);
    origin[id] = cv::Point2f(x, y);
  }
  origin_.swap(origin);
  base_dx_ = base_dx;
  base_dy_ = base_dy;
  detected_ = origin_.size();
  klt_ = std::move(klt);
  return true;
}

void KltTranslationTracker::reset(const cv::Mat& reference) {
  const cv::Mat gray = to_tracking_gray(reference);
  require_texture(gray, cv::Rect(0, 0, gray.cols, gray.rows), options_.min_texture);
  if (!detect(gray, 0, 0)) {
    std::ostringstream os;
    os << "textureless scene: fewer than klt_min_features = " << options_.klt_min_features
       << " KLT features in the reference";
    throw std::runtime_error(os.str());
  }
  size_ = gray.size();
  reference_.gray = gray.clone();
  reference_.points = klt_->getFeatures();
  reference_.ids = klt_->getFeaturesId();
  reference_.origin = origin_;
  last_gray_ = reference_.gray;
  last_points_ = reference_.points;
  last_ids_ = reference_.ids;
  reinitialisations_ = 0;
}

bool KltTranslationTracker::measure(const cv::Mat& gray, FrameTranslation& out) {
  klt_->track(gray);
  std::vector<double> ddx, ddy;
  const int n = klt_->getNbFeatures();
  ddx.reserve(n);
  ddy.reserve(n);
  for (int i = 0; i < n; ++i) {
    long id;
    float x, y;
    klt_->getFeature(i, id, x, y);
    const auto it = origin_.find(id);
    if (it == origin_.end()) continue;
    ddx.push_back(x - it->second.x);
    ddy.push_back(y - it->second.y);
  }
  std::ostringstream os;
  if (static_cast<int>(ddx.size()) < options_.klt_min_features) {
    os << "lost: " << ddx.size() << " KLT features left < klt_min_features "
       << options_.klt_min_features;
    out.reason = os.str();
    return false;
  }
  const double mx = median(ddx), my = median(ddy);
  double sx = 0, sy = 0;
  int inliers = 0;
  for (size_t i = 0; i < ddx.size(); ++i) {
    if (std::hypot(ddx[i] - mx, ddy[i] - my) <= options_.klt_inlier_px) {
      sx += ddx[i];
      sy += ddy[i];
      ++inliers;
    }
  }
  out.features = inliers;
  out.score = static_cast<double>(inliers) / static_cast<double>(ddx.size());
  if (inliers < options_.klt_min_features) {
    os << "lost: " << inliers << " KLT inliers within " << options_.klt_inlier_px
       << " px < klt_min_features " << options_.klt_min_features;
    out.reason = os.str();
    return false;
  }
  out.ok = true;
  out.reason.clear();
  out.dx = base_dx_ + sx / inliers;
  out.dy = base_dy_ + sy / inliers;
  return true;
}

FrameTranslation KltTranslationTracker::track(const cv::Mat& frame) {
  FrameTranslation out;
  if (!klt_) throw std::logic_error("KltTranslationTracker::track before reset");
  cv::Mat gray;
  if (!tracking_frame(frame, size_, gray, out.reason)) return out;
  if (!measure(gray, out)) {
    // Try straight from the reference (out-of-order frames, a jump); else go on from the last
    // good frame, the loss reported.
    const std::map<long, cv::Point2f> origin = origin_;
    const double bx = base_dx_, by = base_dy_;
    restart(reference_.gray, reference_.points, reference_.ids);
    origin_ = reference_.origin;
    base_dx_ = base_dy_ = 0;
    FrameTranslation again;
    if (measure(gray, again)) {
      out = again;
    } else {
      restart(last_gray_, last_points_, last_ids_);
      origin_ = origin;
      base_dx_ = bx;
      base_dy_ = by;
      return out;
    }
  }
  // Renew the features on this frame (offsets chained) before too many have left.
  if (out.features < std::max<int>(2 * options_.klt_min_features, static_cast<int>(detected_ / 2))) {
    if (detect(gray, out.dx, out.dy)) {
      ++reinitialisations_;
      out.reinitialised = true;
    }
  }
  last_gray_ = gray.clone();
  last_points_ = klt_->getFeatures();
  last_ids_ = klt_->getFeaturesId();
  return out;
}

}  // namespace erfinv_stage
