#include <boost/math/quadrature/gauss.hpp>

#include <algorithm>
#include <cmath>

#include "erfinv_stage/core/errors.hpp"
#include "rtd_shape.hpp"

namespace erfinv_stage {

using Gauss = boost::math::quadrature::gauss<double, 15>;

double RtdShape::integral(double a, double b) const {
  if (a == b) return 0.0;
  return Gauss::integrate([this](double y) { return value(y); }, a, b);
}

double RtdShape::effort_integral(double a, double b) const {
  if (a == b) return 0.0;
  return Gauss::integrate(
      [this](double y) {
        const double v = value(y), d = slope(y);
        return d * d / (v * v * v * v * v);
      },
      a, b);
}

namespace {

class UniformShape : public RtdShape {
 public:
  std::string name() const override { return "uniform"; }
  double value(double) const override { return 1.0; }
  double slope(double) const override { return 0.0; }
};

class GaussianShape : public RtdShape {
 public:
  explicit GaussianShape(double delta) : delta_(delta) {}
  std::string name() const override { return "gaussian"; }
  double value(double y) const override { return std::exp(-y * y / (2 * delta_ * delta_)); }
  double slope(double y) const override { return -y / (delta_ * delta_) * value(y); }

 private:
  double delta_;
};

class ParabolicShape : public RtdShape {
 public:
  ParabolicShape(double b, double c) : b_(b), c_(c) {}
  std::string name() const override { return "parabolic_rtd"; }
  double value(double y) const override { return c_ - b_ * y * y; }
  double slope(double y) const override { return -2 * b_ * y; }

 private:
  double b_, c_;
};

// Samples on [-gamma, gamma] (validated, symmetric): the segment lookup both table shapes share.
class SampledShape : public RtdShape {
 public:
  SampledShape(std::vector<double> y, std::vector<double> v) : y_(std::move(y)), v_(std::move(v)) {}
  std::vector<double> breakpoints() const override {
    return std::vector<double>(y_.begin() + 1, y_.end() - 1);
  }

 protected:
  // The segment [y_i, y_{i+1}) holding y (the last one for y >= the last sample).
  std::size_t segment(double y) const {
    const auto it = std::upper_bound(y_.begin(), y_.end(), y);
    const std::size_t i = it == y_.begin() ? 0 : static_cast<std::size_t>(it - y_.begin()) - 1;
    return std::min(i, y_.size() - 2);
  }
  std::vector<double> y_, v_;
};

class TableShape : public SampledShape {
 public:
  using SampledShape::SampledShape;
  std::string name() const override { return "table"; }
  double value(double y) const override {
    const std::size_t i = segment(y);
    const double w = (y - y_[i]) / (y_[i + 1] - y_[i]);
    return v_[i] + w * (v_[i + 1] - v_[i]);
  }
  double slope(double y) const override {
    const std::size_t i = segment(y);
    return (v_[i + 1] - v_[i]) / (y_[i + 1] - y_[i]);
  }
};

// value = s^(-1/2) with s (the squared speed up to scale) linear between samples: the
// acceleration -tau_r' / tau_r^3 = s' / 2 (over the scale squared) is constant on each segment.
class AccelerationTableShape : public SampledShape {
 public:
  AccelerationTableShape(std::vector<double> y, const std::vector<double>& v)
      : SampledShape(std::move(y), v) {
    for (double x : v) s_.push_back(1.0 / (x * x));
  }
  std::string name() const override { return "optimal"; }
  double value(double y) const override { return 1.0 / std::sqrt(squared_speed(segment(y), y)); }
  double slope(double y) const override {
    const std::size_t i = segment(y);
    const double s = squared_speed(i, y);
    return -0.5 * gradient(i) / (s * std::sqrt(s));
  }
  double integral(double a, double b) const override {
    return sum_over_segments(a, b, [](double, double integral) { return integral; });
  }
  // slope^2 / value^5 = s'^2 value / 4 on a segment.
  double effort_integral(double a, double b) const override {
    return sum_over_segments(
        a, b, [](double ds, double integral) { return 0.25 * ds * ds * integral; });
  }

 private:
  double gradient(std::size_t i) const { return (s_[i + 1] - s_[i]) / (y_[i + 1] - y_[i]); }
  double squared_speed(std::size_t i, double y) const {
    const double w = (y - y_[i]) / (y_[i + 1] - y_[i]);
    return s_[i] + w * (s_[i + 1] - s_[i]);
  }
  // Sum over the segments met by [a, b] of term(s', integral of value there), where the
  // integral of s^(-1/2) over [p, q] is 2 (q - p) / (sqrt s(p) + sqrt s(q)) (no cancellation).
  template <class Term>
  double sum_over_segments(double a, double b, Term term) const {
    double total = 0;
    for (std::size_t i = segment(a); a < b; ++i) {
      const double q = i + 2 < y_.size() ? std::min(b, y_[i + 1]) : b;
      const double piece =
          2 * (q - a) / (std::sqrt(squared_speed(i, a)) + std::sqrt(squared_speed(i, q)));
      total += term(gradient(i), piece);
      a = q;
    }
    return total;
  }
  std::vector<double> s_;
};

std::string at(const std::string& name, std::size_t i) {
  return name + "[" + std::to_string(i) + "]";
}

}  // namespace

std::shared_ptr<const RtdShape> make_uniform_shape() { return std::make_shared<UniformShape>(); }

std::shared_ptr<const RtdShape> make_gaussian_shape(double delta) {
  require_positive("delta", delta);
  return std::make_shared<GaussianShape>(delta);
}

std::shared_ptr<const RtdShape> make_parabolic_shape(double b, double c, double gamma) {
  require_finite("b", b);
  require_positive("c", c);
  require_positive("gamma", gamma);
  const double edge = c - b * gamma * gamma;
  if (!(edge > 0))
    throw InvalidArgument("b", b,
                          "must be < c / gamma^2 = " + number(c / (gamma * gamma)) +
                              " s/mm^3 (the RTD c - b y^2 must stay > 0 on the window)");
  return std::make_shared<ParabolicShape>(b, c);
}

namespace {

// The samples of a table shape, checked and spanning [-gamma, gamma] (a half table mirrored).
std::pair<std::vector<double>, std::vector<double>> symmetric_samples(
    const std::vector<double>& y, const std::vector<double>& value, double gamma) {
  require_positive("gamma", gamma);
  if (y.size() != value.size())
    throw InvalidArgument("table_value size", static_cast<double>(value.size()),
                          "must equal the table_y size " + std::to_string(y.size()));
  if (y.size() < 2)
    throw InvalidArgument("table_y size", static_cast<double>(y.size()), "must be >= 2");
  for (std::size_t i = 0; i < y.size(); ++i) {
    require_finite(at("table_y", i), y[i]);
    require_finite(at("table_value", i), value[i]);
    if (!(value[i] > 0))
      throw InvalidArgument(at("table_value", i), value[i],
                            "must be > 0 (a zero RTD means infinite speed)");
    if (i > 0 && !(y[i] > y[i - 1]))
      throw InvalidArgument(at("table_y", i), y[i],
                            "must be > table_y[" + std::to_string(i - 1) + "] = " +
                                number(y[i - 1]) + " (strictly ascending)");
  }
  const double tol = 1e-9 * gamma;
  if (std::fabs(y.back() - gamma) > tol)
    throw InvalidArgument(at("table_y", y.size() - 1), y.back(),
                          "must equal gamma = " + number(gamma) + " mm (the table spans the window)",
                          gamma);
  std::vector<double> ys, vs;
  if (y.front() == 0.0) {  // half table [0, gamma]: mirror it
    for (std::size_t i = y.size() - 1; i > 0; --i) {
      ys.push_back(-y[i]);
      vs.push_back(value[i]);
    }
    ys.insert(ys.end(), y.begin(), y.end());
    vs.insert(vs.end(), value.begin(), value.end());
  } else {
    if (std::fabs(y.front() + gamma) > tol)
      throw InvalidArgument("table_y[0]", y.front(),
                            "must equal -gamma = " + number(-gamma) +
                                " mm, or 0 for a half table that is mirrored",
                            -gamma);
    const std::size_t n = y.size();
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t j = n - 1 - i;
      if (std::fabs(y[i] + y[j]) > tol)
        throw InvalidArgument(at("table_y", i), y[i],
                              "must equal -table_y[" + std::to_string(j) + "] = " +
                                  number(-y[j]) + " mm (the RTD shape is symmetric)",
                              -y[j]);
      if (std::fabs(value[i] - value[j]) > 1e-9 * std::max(value[i], value[j]))
        throw InvalidArgument(at("table_value", i), value[i],
                              "must equal table_value[" + std::to_string(j) + "] = " +
                                  number(value[j]) + " (the RTD shape is symmetric)",
                              value[j]);
    }
    ys = y;
    vs = value;
  }
  ys.front() = -gamma;
  ys.back() = gamma;
  return {std::move(ys), std::move(vs)};
}

}  // namespace

std::shared_ptr<const RtdShape> make_table_shape(const std::vector<double>& y,
                                                 const std::vector<double>& value, double gamma) {
  auto samples = symmetric_samples(y, value, gamma);
  return std::make_shared<TableShape>(std::move(samples.first), std::move(samples.second));
}

std::shared_ptr<const RtdShape> make_acceleration_table_shape(const std::vector<double>& y,
                                                              const std::vector<double>& value,
                                                              double gamma) {
  auto samples = symmetric_samples(y, value, gamma);
  return std::make_shared<AccelerationTableShape>(std::move(samples.first), samples.second);
}

ParabolicRtdCoefficients parabolic_rtd_coefficients(double tau, double gamma, double entry_speed) {
  require_positive("tau", tau);
  require_positive("gamma", gamma);
  require_finite("entry_speed", entry_speed);
  const double v_min = 2 * gamma / (3 * tau);
  if (!(entry_speed > v_min))
    throw InvalidArgument("entry_speed", entry_speed,
                          "must be > 2 gamma / (3 tau) = " + number(v_min) +
                              " mm/s for parabolic_rtd (gamma = " + number(gamma) + " mm, tau = " +
                              number(tau) + " s): slower edges leave c - b y^2 <= 0 at x_eps",
                          v_min);
  const double b = 3 * (tau - 2 * gamma / entry_speed) / (4 * gamma * gamma * gamma);
  return {b, 1.0 / entry_speed + b * gamma * gamma};
}

}  // namespace erfinv_stage
