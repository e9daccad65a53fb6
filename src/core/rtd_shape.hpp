// Symmetric, positive RTD shapes tau_r(y) on [-gamma, gamma], up to scale: the input of the
// general profile engine (RtdShapeProfile). Built-ins: uniform, gaussian, parabolic_rtd, table.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace erfinv_stage {

class RtdShape {
 public:
  virtual ~RtdShape() = default;
  virtual std::string name() const = 0;
  virtual double value(double y) const = 0;  // > 0, any scale
  virtual double slope(double y) const = 0;  // d value / dy (right derivative at kinks)
  // Points inside (-gamma, gamma) where value or slope is not smooth (table samples).
  virtual std::vector<double> breakpoints() const { return {}; }
  // The integral of value over [a, b], a <= b, with no breakpoint strictly inside. Default:
  // 15-point Gauss-Legendre (exact for the polynomial shapes); a closed form overrides it.
  virtual double integral(double a, double b) const;
  // The same for slope^2 / value^5, the integrand of the control effort (rtd_shape_profile.hpp).
  virtual double effort_integral(double a, double b) const;
};

std::shared_ptr<const RtdShape> make_uniform_shape();
// exp(-y^2 / (2 delta^2))
std::shared_ptr<const RtdShape> make_gaussian_shape(double delta);
// c - b y^2 (b may be negative); must stay > 0 on [-gamma, gamma].
std::shared_ptr<const RtdShape> make_parabolic_shape(double b, double c, double gamma);
// Linear interpolation of samples; `y` strictly ascending and either spanning [-gamma, gamma]
// symmetrically or starting at 0 (mirrored), all values > 0. Throws InvalidArgument.
std::shared_ptr<const RtdShape> make_table_shape(const std::vector<double>& y,
                                                 const std::vector<double>& value, double gamma);

// The designed ("optimal") shape: samples as make_table_shape, but joined so that the carriage's
// acceleration is constant between samples: 1 / value^2 (the squared speed, up to scale) is
// linear in y there. Integrals are closed form, so tall narrow peaks (a near-rest at x_eps)
// are exact. Throws InvalidArgument as make_table_shape.
std::shared_ptr<const RtdShape> make_acceleration_table_shape(const std::vector<double>& y,
                                                              const std::vector<double>& value,
                                                              double gamma);

// The entry-speed-matched parabolic RTD (docs/MATH.md §5.5): tau_r(+-gamma) = 1/v_e, integral tau:
// b = 3 (tau - 2 gamma / v_e) / (4 gamma^3), c = 1/v_e + b gamma^2.
struct ParabolicRtdCoefficients {
  double b, c;
};
ParabolicRtdCoefficients parabolic_rtd_coefficients(double tau, double gamma, double entry_speed);

}  // namespace erfinv_stage
