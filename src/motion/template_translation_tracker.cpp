#include "erfinv_stage/template_translation_tracker.hpp"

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

#include "erfinv_stage/errors.hpp"
#include "erfinv_stage/tracking_image.hpp"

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

void TemplateTranslationTracker::init_template(const cv::Mat& gray) {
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
  const cv::Rect zone_rect((gray.cols - w) / 2, (gray.rows - h) / 2, w, h);
  const double texture = texture_strength(gray, zone_rect);
  if (texture < options_.min_texture) {
    std::ostringstream os;
    os << "textureless scene: RMS gradient " << texture << " < min_texture "
       << options_.min_texture << " (grey levels per px)";
    throw std::runtime_error(os.str());
  }
  zone_ = zone_rect;
  template_frame_ = gray.clone();
  template_ = gray(zone_).clone();

  warp_ = std::make_unique<vpTemplateTrackerWarpTranslation>();
  if (options_.cost == TemplateCost::Zncc)
    tracker_ = std::make_unique<vpTemplateTrackerZNCCInverseCompositional>(warp_.get());
  else
    tracker_ = std::make_unique<vpTemplateTrackerSSDInverseCompositional>(warp_.get());
  tracker_->setSampling(options_.sampling, options_.sampling);
  tracker_->setLambda(0.001);
  tracker_->setIterationMax(static_cast<unsigned>(options_.max_iterations));
  // Each level halves the zone; keep the coarsest level at >= 16 px.
  int levels = options_.pyramid_levels;
  while (levels > 1 && (std::min(w, h) >> (levels - 1)) < 16) --levels;
  if (levels > 1) tracker_->setPyramidal(static_cast<unsigned>(levels), 0);
  // Two triangles covering the zone; ViSP's (x, y) are (column, row).
  const double x0 = zone_.x, y0 = zone_.y, x1 = zone_.x + w - 1, y1 = zone_.y + h - 1;
  vpTemplateTrackerZone zone;
  zone.add(vpTemplateTrackerTriangle(x0, y0, x1, y0, x1, y1));
  zone.add(vpTemplateTrackerTriangle(x0, y0, x1, y1, x0, y1));
  const vpImage<unsigned char> I = to_visp(gray);
  tracker_->initFromZone(I, zone);
}

void TemplateTranslationTracker::reset(const cv::Mat& reference) {
  const cv::Mat gray = to_tracking_gray(reference);
  init_template(gray);
  base_dx_ = base_dy_ = 0;
  last_px_ = last_py_ = 0;
  vel_px_ = vel_py_ = 0;
  have_last_ = true;
  reinitialisations_ = 0;
}

bool TemplateTranslationTracker::register_frame(const cv::Mat& gray, double px, double py,
                                                double& qx, double& qy, double& score,
                                                std::string& reason) {
  const vpImage<unsigned char> I = to_visp(gray);
  vpColVector p(2);
  p[0] = px;
  p[1] = py;
  tracker_->setp(p);
  try {
    tracker_->track(I);
  } catch (const std::exception& e) {
    reason = std::string("ViSP tracking failed: ") + e.what();
    return false;
  }
  const vpColVector q = tracker_->getp();
  qx = q[0];
  qy = q[1];
  if (tracker_->getDiverge() || !std::isfinite(qx) || !std::isfinite(qy)) {
    reason = "template tracker diverged";
    return false;
  }
  score = zncc_at(gray, template_, zone_.x + qx, zone_.y + qy);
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
  if (!tracker_) throw std::logic_error("TemplateTranslationTracker::track before reset");
  cv::Mat gray;
  try {
    gray = to_tracking_gray(frame);
  } catch (const std::exception& e) {
    out.reason = e.what();
    return out;
  }
  if (gray.size() != template_frame_.size()) {
    std::ostringstream os;
    os << "frame size " << gray.cols << "x" << gray.rows << " differs from the reference's "
       << template_frame_.cols << "x" << template_frame_.rows;
    out.reason = os.str();
    return out;
  }
  // Constant-velocity prediction from the last tracked frames.
  double qx = 0, qy = 0, score = 0;
  std::string reason;
  bool ok = register_frame(gray, last_px_ + vel_px_, last_py_ + vel_py_, qx, qy, score, reason);
  if (!ok) {
    // Restart from a global phase-correlation estimate (large or unpredicted motion).
    const cv::Point2d c = coarse_shift(template_frame_, gray);
    std::string reason2;
    ok = register_frame(gray, c.x, c.y, qx, qy, score, reason2);
    if (!ok) reason += "; after a global re-search: " + reason2;
  }
  out.score = score;
  if (!ok) {
    out.reason = reason;
    return out;
  }
  out.ok = true;
  out.dx = base_dx_ + qx;
  out.dy = base_dy_ + qy;
  vel_px_ = qx - last_px_;
  vel_py_ = qy - last_py_;
  last_px_ = qx;
  last_py_ = qy;

  // Renew the template on this frame before the zone (at the predicted next position) leaves
  // the sensor; the offsets chain through base_.
  const double nx = zone_.x + qx + vel_px_, ny = zone_.y + qy + vel_py_;
  const int b = options_.reinit_border;
  if (nx < b || ny < b || nx + zone_.width > gray.cols - b || ny + zone_.height > gray.rows - b) {
    try {
      init_template(gray);
      base_dx_ = out.dx;
      base_dy_ = out.dy;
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
