#include "erfinv_stage/ros/plan_markers.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "erfinv_stage/ros/conversions.hpp"

namespace erfinv_stage {

namespace {

using visualization_msgs::Marker;

std_msgs::ColorRGBA colour(const Rgb& c, float a = 1.0f) {
  std_msgs::ColorRGBA out;
  out.r = c.r;
  out.g = c.g;
  out.b = c.b;
  out.a = a;
  return out;
}

geometry_msgs::Point point(double x_mm, double z_m = 0.0) {
  geometry_msgs::Point p;
  p.x = x_mm * kMetresPerMm;
  p.z = z_m;
  return p;
}

Marker base(const PlanMarkerStyle& style, const std::string& ns, int id, int type) {
  Marker m;
  m.header.frame_id = style.frame_id;
  m.ns = ns;
  m.id = id;
  m.type = type;
  m.action = Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.frame_locked = false;
  return m;
}

}  // namespace

Rgb speed_colour(double u) {
  // A diverging blue - grey - red map (Moreland's cool-warm end points): no green and no
  // magenta, so it never looks like the path or the exposure window.
  u = std::isfinite(u) ? std::clamp(u, 0.0, 1.0) : 0.0;
  const Rgb slow{0.23f, 0.30f, 0.75f}, mid{0.87f, 0.87f, 0.87f}, fast{0.71f, 0.02f, 0.15f};
  const Rgb& a = u < 0.5 ? slow : mid;
  const Rgb& b = u < 0.5 ? mid : fast;
  const float w = static_cast<float>(u < 0.5 ? 2 * u : 2 * u - 1);
  return {a.r + w * (b.r - a.r), a.g + w * (b.g - a.g), a.b + w * (b.b - a.b)};
}

visualization_msgs::MarkerArray plan_markers(const CapturePlan& plan, const Psf& psf_1d,
                                             const PlanMarkerStyle& style) {
  visualization_msgs::MarkerArray array;
  Marker clear;
  clear.header.frame_id = style.frame_id;
  clear.action = Marker::DELETEALL;
  array.markers.push_back(clear);

  const double x_eps = plan.request.x_eps;
  const double gamma = plan.profile ? plan.profile->gamma() : plan.request.profile.gamma;
  const double x_in = x_eps - gamma, x_out = x_eps + gamma;

  // Speed along the path.
  {
    Marker m = base(style, "speed", 0, Marker::LINE_STRIP);
    m.scale.x = style.line_width;
    const double t0 = plan.move.t_begin(), t1 = plan.move.t_end();
    const std::size_t n = std::max<std::size_t>(2, style.max_line_points);
    const double v_peak = plan.peak_speed > 0 ? plan.peak_speed : 1.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double t = t0 + (t1 - t0) * static_cast<double>(i) / static_cast<double>(n - 1);
      const TrajectoryState s = plan.move.state(t);
      m.points.push_back(point(s.x, style.speed_offset_z));
      m.colors.push_back(colour(speed_colour(std::abs(s.v) / v_peak)));
    }
    array.markers.push_back(m);
  }

  // The exposure window as a thick segment on the path.
  {
    Marker m = base(style, "exposure", 0, Marker::LINE_LIST);
    m.scale.x = style.window_width;
    m.color = colour(kExposureColour);
    m.points = {point(x_in), point(x_out)};
    // A hair in front of the path (rviz's default view looks along +y), so it is not z-fighting.
    m.pose.position.y = -style.window_width / 2;
    array.markers.push_back(m);
  }

  // Entry, x_eps and exit.
  {
    // Small spheres sitting on top of the window segment, so they do not hide it.
    Marker m = base(style, "points", 0, Marker::SPHERE_LIST);
    const double d = style.window_width * 0.8;
    m.scale.x = m.scale.y = m.scale.z = d;
    const double z = style.window_width / 2 + d / 2;
    m.points = {point(x_in, z), point(x_eps, z), point(x_out, z)};
    m.colors = {colour({1.0f, 0.85f, 0.0f}), colour({1.0f, 1.0f, 1.0f}), colour({0.0f, 0.8f, 1.0f})};
    m.color = colour({1.0f, 1.0f, 1.0f});
    array.markers.push_back(m);
  }
  {
    Marker m = base(style, "x_eps", 0, Marker::LINE_LIST);
    m.scale.x = style.line_width * 0.5;
    m.color = colour({1.0f, 1.0f, 1.0f}, 0.8f);
    m.points = {point(x_eps, style.window_width), point(x_eps, style.bar_height * 1.1)};
    array.markers.push_back(m);
  }

  // The RTD as a bar plot: PSF pixel k covers [(k-c-1/2), (k-c+1/2)] / px_per_mm around x_eps.
  {
    const cv::Mat& k = psf_1d.kernel;
    double k_max = 0;
    cv::minMaxLoc(k, nullptr, &k_max);
    const int n = static_cast<int>(k.total());
    const double c = (n - 1) / 2.0;
    const double pixel_mm = 1.0 / psf_1d.px_per_mm;
    for (int i = 0; i < n; ++i) {
      const double value = k.at<float>(i);
      const double h = k_max > 0 ? style.bar_height * value / k_max : 0.0;
      Marker m = base(style, "rtd", i, Marker::CUBE);
      m.pose.position = point(x_eps + (i - c) * pixel_mm, h / 2);
      m.scale.x = 0.85 * pixel_mm * kMetresPerMm;
      m.scale.y = 0.85 * pixel_mm * kMetresPerMm;
      m.scale.z = std::max(h, 1e-6);  // rviz drops zero-size cubes; keep every pixel's bar
      m.color = colour({1.0f, 0.55f, 0.0f}, 0.9f);
      array.markers.push_back(m);
    }
  }

  // The label.
  {
    Marker m = base(style, "label", 0, Marker::TEXT_VIEW_FACING);
    m.pose.position = point(x_eps, style.bar_height * 1.35);
    m.scale.z = style.bar_height * 0.18;
    m.color = colour({1.0f, 1.0f, 1.0f});
    char text[256];
    const double delta = plan.profile ? plan.profile->delta() : 0.0;
    std::snprintf(text, sizeof text, "%s  delta=%.4g mm  t_f=%.4g s  E=%.4g mm s^-1.5",
                  plan.profile ? plan.profile->name().c_str() : plan.request.profile.name.c_str(),
                  delta, plan.t_final, plan.control_effort);
    m.text = text;
    array.markers.push_back(m);
  }
  return array;
}

}  // namespace erfinv_stage
