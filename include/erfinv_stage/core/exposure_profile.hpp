// The motion inside the exposure window, in window coordinates (docs/MATH.md §1):
//   s = t - t_c in [-tau/2, tau/2],  y = x - x_eps in [-gamma, gamma].
// Every profile moves monotonically from y = -gamma to y = +gamma (it may rest, never reverse).
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace erfinv_stage {

class ExposureProfile {
 public:
  virtual ~ExposureProfile() = default;

  virtual std::string name() const = 0;
  virtual double tau() const = 0;    // exposure duration, s
  virtual double gamma() const = 0;  // window half-length, mm

  virtual double position(double s) const = 0;      // y(s), mm
  virtual double velocity(double s) const = 0;      // mm/s
  virtual double acceleration(double s) const = 0;  // mm/s^2

  // First time s at which the carriage reaches y (exact: closed form where one exists).
  virtual double time_at(double y) const = 0;
  // Residence time spent in [-gamma, y], s: 0 at -gamma, tau at +gamma, Dirac masses
  // (rests) counted once y reaches them. The PSF is built by differencing this.
  virtual double residence_cdf(double y) const = 0;
  // The continuous part of the RTD, tau_r(y) = 1 / xdot, s/mm.
  virtual double residence_density(double y) const = 0;

  virtual double entry_speed() const = 0;         // speed at y = -gamma (and +gamma), mm/s
  virtual double entry_acceleration() const = 0;  // acceleration just inside the entry, mm/s^2
  virtual double min_speed() const = 0;           // mm/s
  virtual double peak_speed() const = 0;          // mm/s
  virtual double peak_acceleration() const = 0;   // max |xddot| in the window, mm/s^2
  // E = sqrt(integral over the window of xddot^2 dt), eq. 15, mm s^-1.5.
  virtual double control_effort() const = 0;

  // Gaussian-RTD parameters for reports; 0 where they do not apply.
  virtual double delta() const { return 0.0; }
  virtual double amplitude() const { return 0.0; }

 protected:
  // Arguments outside the window are clamped to it (the profile holds its end states there);
  // NaN throws InvalidArgument.
  double clamp_time(double s) const;
  double clamp_position(double y) const;
};

}  // namespace erfinv_stage
