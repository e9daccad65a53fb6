#include "erfinv_stage/imaging/exposure_renderer.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/imaging/scene.hpp"

namespace erfinv_stage {
namespace {

// out += weight * bilinear view of `scene` (any depth) with top-left at `origin`, size of out.
// The caller has checked that every sample position lies within the scene.
void add_bilinear(const cv::Mat& scene, cv::Point2d origin, double weight, cv::Mat& out) {
  const int ix = static_cast<int>(std::floor(origin.x)), iy = static_cast<int>(std::floor(origin.y));
  const double fx = origin.x - ix, fy = origin.y - iy;
  const cv::Size size = out.size();
  auto add = [&](int dx, int dy, double w) {
    if (w == 0.0) return;
    cv::scaleAdd(scene(cv::Rect(ix + dx, iy + dy, size.width, size.height)), weight * w, out, out);
  };
  add(0, 0, (1 - fx) * (1 - fy));
  add(1, 0, fx * (1 - fy));
  add(0, 1, (1 - fx) * fy);
  add(1, 1, fx * fy);
}

}  // namespace

ExposureRenderer::ExposureRenderer(cv::Mat scene, CameraModel camera, double scene_center_x_mm,
                                   cv::Point2d view_offset_px)
    : scene_(std::move(scene)), camera_(camera), scene_center_x_(scene_center_x_mm),
      view_offset_(view_offset_px) {
  validate_scene(scene_);
  camera_.validate();
  if (camera_.fy() != camera_.focal_length_px)
    throw InvalidArgument("focal_length_y_px", camera_.fy(),
                          "must equal focal_length_px = " + number(camera_.focal_length_px) +
                              " (or be 0): the scene is rendered with square pixels");
  require_finite("scene_center_x_mm", scene_center_x_);
  require_finite("view offset (px)", view_offset_.x);
  require_finite("view offset (px)", view_offset_.y);
  px_per_mm_ = camera_.px_per_mm();
  u_ = camera_.image_motion_direction();
}

cv::Point2d ExposureRenderer::view_origin(double x) const {
  const cv::Rect roi = camera_.effective_roi();
  const cv::Point2d c_scene((scene_.cols - 1) / 2.0, (scene_.rows - 1) / 2.0);
  const double d = (x - scene_center_x_) * px_per_mm_;
  return c_scene - camera_.principal_point() + view_offset_ + cv::Point2d(roi.x, roi.y) - u_ * d;
}

std::pair<double, double> ExposureRenderer::feasible_range() const {
  const cv::Rect roi = camera_.effective_roi();
  double lo = -std::numeric_limits<double>::infinity(), hi = -lo;
  const cv::Point2d o = view_origin(scene_center_x_);
  // Along each axis the origin is o - u_k * ppm * (x - x_c); it must lie in [0, scene - roi].
  auto axis = [&](double o_k, double u_k, int scene_size, int roi_size) {
    const double max_origin = scene_size - roi_size;
    if (u_k == 0.0) {
      if (o_k < 0 || o_k > max_origin) lo = 1, hi = 0;  // never inside
      return;
    }
    double a = scene_center_x_ + (o_k - 0.0) / (u_k * px_per_mm_);
    double b = scene_center_x_ + (o_k - max_origin) / (u_k * px_per_mm_);
    if (a > b) std::swap(a, b);
    lo = std::max(lo, a);
    hi = std::min(hi, b);
  };
  axis(o.x, u_.x, scene_.cols, roi.width);
  axis(o.y, u_.y, scene_.rows, roi.height);
  return {lo, hi};
}

void ExposureRenderer::check_in_scene(double x_min, double x_max) const {
  require_finite("carriage x_min", x_min);
  require_finite("carriage x_max", x_max);
  const cv::Rect roi = camera_.effective_roi();
  double worst = 0, worst_x = x_min;
  std::string side;
  for (double x : {x_min, x_max}) {
    const cv::Point2d o = view_origin(x);
    const struct { double over; const char* name; } edges[] = {
        {-o.x, "left"}, {o.x + roi.width - scene_.cols, "right"},
        {-o.y, "top"}, {o.y + roi.height - scene_.rows, "bottom"}};
    for (const auto& e : edges)
      if (e.over > worst + 1e-9) worst = e.over, worst_x = x, side = e.name;
  }
  if (worst <= 1e-9) return;
  const auto [lo, hi] = feasible_range();
  std::ostringstream bound;
  bound.precision(6);
  bound << "the " << roi.width << "x" << roi.height << " px ROI leaves the " << scene_.cols << "x"
        << scene_.rows << " px scene by " << worst << " px (" << worst / px_per_mm_
        << " mm) at its " << side << " edge; at " << px_per_mm_ << " px/mm with the scene centred at x = "
        << scene_center_x_ << " mm, the carriage must stay within ";
  if (lo <= hi)
    bound << "[" << lo << ", " << hi << "] mm";
  else
    bound << "nothing (the ROI is larger than the scene)";
  bound << "; use a larger scene, a smaller ROI or a smaller motion";
  const double nearest = lo <= hi ? std::clamp(worst_x, lo, hi) : NAN;
  throw InvalidArgument("carriage x", worst_x, bound.str(), nearest);
}

cv::Mat ExposureRenderer::view(double x) const {
  check_in_scene(x, x);
  const cv::Rect roi = camera_.effective_roi();
  cv::Mat out(roi.size(), CV_32FC1, cv::Scalar(0));
  add_bilinear(scene_, view_origin(x), 1.0, out);
  return out;
}

void ExposureRenderer::padded_view(double x, int pad_x, int pad_y, cv::Mat& inside, cv::Mat& out) const {
  // The ROI grown by the pad, where it lies inside the scene; replicated beyond. check_window has
  // made sure that every pixel the motion reaches is inside, so replicated pixels get no weight.
  const cv::Rect roi = camera_.effective_roi();
  const cv::Point2d o = view_origin(x) - cv::Point2d(pad_x, pad_y);
  const cv::Size full(roi.width + 2 * pad_x, roi.height + 2 * pad_y);
  const int c0 = std::max(0, static_cast<int>(std::ceil(-o.x)));
  const int r0 = std::max(0, static_cast<int>(std::ceil(-o.y)));
  const int c1 = std::min(full.width - 1, static_cast<int>(std::floor(scene_.cols - 1 - o.x)));
  const int r1 = std::min(full.height - 1, static_cast<int>(std::floor(scene_.rows - 1 - o.y)));
  if (r1 < r0 || c1 < c0) throw InvalidArgument("carriage x", x, "puts the padded view outside the scene");
  inside.create(r1 - r0 + 1, c1 - c0 + 1, CV_32FC1);
  inside.setTo(0);
  add_bilinear(scene_, o + cv::Point2d(c0, r0), 1.0, inside);
  cv::copyMakeBorder(inside, out, r0, full.height - 1 - r1, c0, full.width - 1 - c1, cv::BORDER_REPLICATE);
}

void ExposureRenderer::check_window(const SampledMotion& motion, double t_begin, double t_end) const {
  require_finite("exposure t_begin", t_begin);
  require_finite("exposure t_end", t_end);
  if (!(t_end > t_begin))
    throw InvalidArgument("exposure t_end", t_end, "must be > t_begin = " + number(t_begin));
  const auto [lo, hi] = motion.range(t_begin, t_end);
  check_in_scene(lo, hi);
}

Psf ExposureRenderer::psf(const SampledMotion& motion, double t_begin, double t_end, double x_ref) const {
  return psf_from_samples(motion.t(), motion.x(), t_begin, t_end, x_ref, px_per_mm_,
                          camera_.motion_angle_deg, PsfSource::Executed);
}

// Intermediate images of render_fast_into. render_short keeps one set per thread, so that a
// stream of frames of one size reuses them (glibc hands freed megabyte buffers back to the
// kernel, and the page faults of a fresh one cost more than the arithmetic of a short frame);
// render_fast (the long exposure, ~10 MB each) does not hold on to its own.
struct ExposureRenderer::Scratch {
  cv::Mat inside, padded, blurred, kernel;
};

cv::Mat ExposureRenderer::render_fast(const SampledMotion& motion, double t_begin, double t_end,
                                      double x_ref, Psf* kernel) const {
  cv::Mat out;
  Scratch scratch;
  render_fast_into(motion, t_begin, t_end, x_ref, kernel, scratch, out);
  return out;
}

void ExposureRenderer::render_fast_into(const SampledMotion& motion, double t_begin, double t_end,
                                        double x_ref, Psf* kernel, Scratch& s, cv::Mat& out) const {
  check_window(motion, t_begin, t_end);
  require_finite("x_ref", x_ref);
  Psf k = psf(motion, t_begin, t_end, x_ref);
  const int pad_x = (k.kernel.cols - 1) / 2, pad_y = (k.kernel.rows - 1) / 2;
  padded_view(x_ref, pad_x, pad_y, s.inside, s.padded);
  // filter2D correlates; B = K (x) L is a convolution, hence the flipped kernel.
  cv::flip(k.kernel, s.kernel, -1);
  cv::filter2D(s.padded, s.blurred, CV_32F, s.kernel, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  const cv::Rect roi = camera_.effective_roi();
  s.blurred(cv::Rect(pad_x, pad_y, roi.width, roi.height)).copyTo(out);
  if (kernel) *kernel = std::move(k);
}

cv::Mat ExposureRenderer::render_reference(const SampledMotion& motion, double t_begin,
                                           double t_end, double max_step_px) const {
  check_window(motion, t_begin, t_end);
  require_positive("max_step_px", max_step_px);
  cv::Mat scene64;
  scene_.convertTo(scene64, CV_64F);
  const cv::Rect roi = camera_.effective_roi();
  cv::Mat acc(roi.size(), CV_64FC1, cv::Scalar(0));
  // Break points: the window ends and every sample inside; the motion is linear in between, so
  // equal sub-steps there are equal distances, integrated by the midpoint rule.
  std::vector<double> breaks{t_begin};
  for (double t : motion.t())
    if (t > t_begin && t < t_end) breaks.push_back(t);
  breaks.push_back(t_end);
  const double duration = t_end - t_begin;
  for (std::size_t i = 0; i + 1 < breaks.size(); ++i) {
    const double a = breaks[i], b = breaks[i + 1];
    const double xa = motion.position(a), xb = motion.position(b);
    const int steps = std::max(1, static_cast<int>(std::ceil(std::abs(xb - xa) * px_per_mm_ / max_step_px)));
    const double weight = (b - a) / steps / duration;
    for (int k = 0; k < steps; ++k) {
      const double x = xa + (k + 0.5) / steps * (xb - xa);
      add_bilinear(scene64, view_origin(x), weight, acc);
    }
  }
  cv::Mat out;
  acc.convertTo(out, CV_32F);
  return out;
}

cv::Mat ExposureRenderer::render_short(const SampledMotion& motion, double t, double exposure) const {
  cv::Mat out;
  render_short(motion, t, exposure, out);
  return out;
}

void ExposureRenderer::render_short(const SampledMotion& motion, double t, double exposure,
                                    cv::Mat& out) const {
  require_finite("frame time", t);
  require_non_negative("frame exposure", exposure);
  const double x_t = motion.position(t);
  if (exposure == 0.0) {
    view(x_t).copyTo(out);
    return;
  }
  // The motion over the frame alone, with rests at the end positions outside the sampled span.
  const double a = t - exposure / 2, b = t + exposure / 2;
  std::vector<double> ts{a}, xs{motion.position(a)};
  const auto& mt = motion.t();
  for (auto i = std::upper_bound(mt.begin(), mt.end(), a); i != mt.end() && *i < b; ++i) {
    ts.push_back(*i);
    xs.push_back(motion.x()[i - mt.begin()]);
  }
  ts.push_back(b);
  xs.push_back(motion.position(b));
  thread_local Scratch scratch;
  render_fast_into(SampledMotion(std::move(ts), std::move(xs)), a, b, x_t, nullptr, scratch, out);
}

}  // namespace erfinv_stage
