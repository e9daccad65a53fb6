#include "template_translation_tracker.hpp"

#include <visp3/core/vpImage.h>
#include <visp3/core/vpImageConvert.h>
#include <visp3/tt/vpTemplateTrackerSSDInverseCompositional.h>
#include <visp3/tt/vpTemplateTrackerWarpTranslation.h>
#include <visp3/tt/vpTemplateTrackerZNCCInverseCompositional.h>
#include <visp3/tt/vpTemplateTrackerZone.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "erfinv_stage/core/errors.hpp"
#include "tracking_image.hpp"

namespace erfinv_stage {

namespace {

vpImage<unsigned char> to_visp(const cv::Mat& gray) {
  vpImage<unsigned char> I;
  vpImageConvert::convert(gray, I);
  return I;
}

// Global shift of `frame` against `ref` (content displacement), to restart a lost track.
cv::Point2d coarse_shift(const cv::Mat& ref, const cv::Mat& frame) {
  cv::Mat a, b, window;
  ref.convertTo(a, CV_32F);
  frame.convertTo(b, CV_32F);
  cv::createHanningWindow(window, a.size(), CV_32F);
  return cv::phaseCorrelate(a, b, window);
}

}  // namespace

TemplateTranslationTracker::TemplateTranslationTracker(const TrackerOptions& options)
    : options_(options) {
  require_at_least("tracker.template_width", options.template_width, 16);
  require_at_least("tracker.template_height", options.template_height, 16);
  require_at_least("tracker.pyramid_levels", options.pyramid_levels, 1);
  require_in_range("tracker.pyramid_levels", options.pyramid_levels, 1, 6);
  require_in_range("tracker.sampling", options.sampling, 1, 8);
  require_at_least("tracker.max_iterations", options.max_iterations, 1);
  require_in_range("tracker.min_zncc", options.min_zncc, -1.0, 1.0);
  require_non_negative("tracker.min_texture", options.min_texture);
  require_non_negative("tracker.margin", options.margin);
  require_non_negative("tracker.reinit_border", options.reinit_border);
}

TemplateTranslationTracker::~TemplateTranslationTracker() = default;

cv::Rect TemplateTranslationTracker::zone() const {
  return keyframes_.empty() ? cv::Rect() : keyframes_[current_]->zone;
}

std::unique_ptr<TemplateTranslationTracker::Keyframe> TemplateTranslationTracker::make_keyframe(
    const cv::Mat& gray) const {
  // Centred zone, at most 60% of each side so that the content can move by 20% of the image
  // before the template is renewed.
  const int w = std::min(options_.template_width,
                         std::min(gray.cols - 2 * options_.margin, gray.cols * 3 / 5));
  const int h = std::min(options_.template_height,
                         std::min(gray.rows - 2 * options_.margin, gray.rows * 3 / 5));
  if (w < 16 || h < 16) {
    throw InvalidArgument("image.width", std::min(gray.cols, gray.rows),
                          "too small for a 16 x 16 template with a " +
                              number(options_.margin) + " px margin");
  }
  auto k = std::make_unique<Keyframe>();
  k->zone = cv::Rect((gray.cols - w) / 2, (gray.rows - h) / 2, w, h);
  require_texture(gray, k->zone, options_.min_texture);
  k->frame = gray.clone();
  k->templ = gray(k->zone).clone();
  k->warp = std::make_unique<vpTemplateTrackerWarpTranslation>();
  if (options_.cost == TemplateCost::Zncc)
    k->tracker = std::make_unique<vpTemplateTrackerZNCCInverseCompositional>(k->warp.get());
  else
    k->tracker = std::make_unique<vpTemplateTrackerSSDInverseCompositional>(k->warp.get());
  k->tracker->setSampling(options_.sampling, options_.sampling);
  k->tracker->setLambda(0.001);
  k->tracker->setIterationMax(static_cast<unsigned>(options_.max_iterations));
  // Each level halves the zone; keep the coarsest level at >= 16 px.
  int levels = options_.pyramid_levels;
  while (levels > 1 && (std::min(w, h) >> (levels - 1)) < 16) --levels;
  if (levels > 1) k->tracker->setPyramidal(static_cast<unsigned>(levels), 0);
  // Two triangles covering the zone; ViSP's (x, y) are (column, row).
  const double x0 = k->zone.x, y0 = k->zone.y, x1 = k->zone.x + w - 1, y1 = k->zone.y + h - 1;
  vpTemplateTrackerZone zone;
  zone.add(vpTemplateTrackerTriangle(x0, y0, x1, y0, x1, y1));
  zone.add(vpTemplateTrackerTriangle(x0, y0, x1, y1, x0, y1));
  const vpImage<unsigned char> I = to_visp(gray);
  k->tracker->initFromZone(I, zone);
  return k;
}

void TemplateTranslationTracker::reset(const cv::Mat& reference) {
  const cv::Mat gray = to_tracking_gray(reference);
  auto k = make_keyframe(gray);
  keyframes_.clear();
  keyframes_.push_back(std::move(k));
  current_ = 0;
  last_px_ = last_py_ = 0;
  vel_px_ = vel_py_ = 0;
  reinitialisations_ = 0;
}

bool TemplateTranslationTracker::register_frame(Keyframe& k, const cv::Mat& gray, double px,
                                                double py, double& qx, double& qy, double& score,
                                                std::string& reason) const {
  // ViSP filters (and, pyramidal, downsamples) the whole image it is given: give it only the
  // predicted zone plus a margin, which a translation warp allows exactly (p shifts by the
  // crop's origin). The margin covers the motion the coarsest level can still catch.
  const int levels = std::max(1, options_.pyramid_levels);
  const int m = std::max(16, 8 << (levels - 1));
  const cv::Rect want(static_cast<int>(std::floor(k.zone.x + px)) - m,
                      static_cast<int>(std::floor(k.zone.y + py)) - m, k.zone.width + 2 * m,
                      k.zone.height + 2 * m);
  const cv::Rect crop = want & cv::Rect(0, 0, gray.cols, gray.rows);
  if (crop.width < 16 || crop.height < 16) {
    reason = "template left the image";
    return false;
  }
  const vpImage<unsigned char> I = to_visp(gray(crop).clone());
  vpColVector p(2);
  p[0] = px - crop.x;
  p[1] = py - crop.y;
  k.tracker->setp(p);
  try {
    k.tracker->track(I);
  } catch (const std::exception& e) {
    reason = std::string("ViSP tracking failed: ") + e.what();
    return false;
  }
  const vpColVector q = k.tracker->getp();
  qx = q[0] + crop.x;
  qy = q[1] + crop.y;
  if (k.tracker->getDiverge() || !std::isfinite(qx) || !std::isfinite(qy)) {
    reason = "template tracker diverged";
    return false;
  }
  score = zncc_at(gray, k.templ, k.zone.x + qx, k.zone.y + qy);
  if (score < -0.5) {
    reason = "template left the image";
    return false;
  }
  if (score < options_.min_zncc) {
    std::ostringstream os;
    os << "lost: ZNCC " << score << " < min_zncc " << options_.min_zncc;
    reason = os.str();
    return false;
  }
  return true;
}

FrameTranslation TemplateTranslationTracker::track(const cv::Mat& frame) {
  FrameTranslation out;
  if (keyframes_.empty()) throw std::logic_error("TemplateTranslationTracker::track before reset");
  cv::Mat gray;
  if (!tracking_frame(frame, keyframes_[0]->frame.size(), gray, out.reason)) return out;
  // Constant-velocity prediction against the current keyframe.
  double qx = 0, qy = 0, score = 0;
  std::string reason;
  bool ok = register_frame(*keyframes_[current_], gray, last_px_ + vel_px_, last_py_ + vel_py_,
                           qx, qy, score, reason);
  if (!ok) {
    // Large or unpredicted motion: a global phase-correlation estimate against the current
    // keyframe, then the reference and the other keyframes, newest first.
    std::vector<size_t> order{current_};
    if (current_ != 0) order.push_back(0);
    for (size_t i = keyframes_.size(); i-- > 1;)
      if (i != current_) order.push_back(i);
    for (size_t i : order) {
      Keyframe& k = *keyframes_[i];
      const cv::Point2d c = coarse_shift(k.frame, gray);
      std::string r2;
      if (register_frame(k, gray, c.x, c.y, qx, qy, score, r2)) {
        ok = true;
        if (i != current_) {
          // Continue from this keyframe; the velocity is unknown after a jump.
          current_ = i;
          vel_px_ = vel_py_ = 0;
          last_px_ = qx;
          last_py_ = qy;
        }
        break;
      }
      if (i == current_) reason += "; after a global re-search: " + r2;
    }
  }
  out.score = score;
  if (!ok) {
    out.reason = reason;
    return out;
  }
  const Keyframe& k = *keyframes_[current_];
  out.ok = true;
  out.dx = k.base_dx + qx;
  out.dy = k.base_dy + qy;
  vel_px_ = qx - last_px_;
  vel_py_ = qy - last_py_;
  last_px_ = qx;
  last_py_ = qy;

  // Renew the template on this frame before the zone (at the predicted next position) leaves
  // the sensor; the offsets chain through the keyframe's base.
  const double nx = k.zone.x + qx + vel_px_, ny = k.zone.y + qy + vel_py_;
  const int b = options_.reinit_border;
  if (nx < b || ny < b || nx + k.zone.width > gray.cols - b || ny + k.zone.height > gray.rows - b) {
    try {
      auto fresh = make_keyframe(gray);
      fresh->base_dx = out.dx;
      fresh->base_dy = out.dy;
      if (keyframes_.size() >= kMaxKeyframes) keyframes_.erase(keyframes_.begin() + 1);
      keyframes_.push_back(std::move(fresh));
      current_ = keyframes_.size() - 1;
      last_px_ = last_py_ = 0;
      ++reinitialisations_;
      out.reinitialised = true;
    } catch (const std::exception&) {
      // The new view is flat: keep the old template while it lasts.
    }
  }
  return out;
}

}  // namespace erfinv_stage
