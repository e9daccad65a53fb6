// The RTD optimiser's parameterisation of a symmetric exposure window (internal to design),
// optimal_rtd.hpp describes it: a crawl over [0, c] at v_0 for a time T (c = v_0 T), then knots
// y_i = c + (gamma - c) i / n with speeds v_i, v_n the entry (and, mirrored, exit) speed,
// constant acceleration between knots. Closed forms for its time, CDF and accelerations; spec() writes it as the
// profile "optimal".
#pragma once

#include <vector>

#include "erfinv_stage/core/profile_factory.hpp"

namespace erfinv_stage {

class KnotWindow {
 public:
  KnotWindow(double gamma, int segments);

  int segments() const { return n_; }
  // x = {T (s), v_0, ..., v_n (mm/s)}: n + 2 values, all finite, speeds > 0.
  void set(const std::vector<double>& x);

  double gamma() const { return gamma_; }
  double crawl_time() const { return crawl_time_; }   // T
  double plateau() const { return c_; }              // c = v_0 T, mm
  double knot(int i) const { return c_ + (gamma_ - c_) * i / n_; }  // y_i, i = 0 .. n
  double speed(int i) const { return v_[i]; }        // v_i, i = 0 .. n
  double half_time() const { return time_.back(); }  // time from x_eps to +gamma, s
  // (v_{i+1}^2 - v_i^2) / (2 (y_{i+1} - y_i)), i = 0 .. n-1, mm/s^2.
  double acceleration(int i) const;
  // Time spent in [-gamma, y] (0 at -gamma, 2 half_time() at +gamma), s.
  double cdf(double y) const;
  // The profile "optimal" of duration tau: a half table of tau_r = 1 / v at the knots (the crawl
  // plateau's edge c included when it is wider than 1e-9 gamma).
  ProfileSpec spec(double tau) const;

 private:
  double from_centre(double u) const;  // time spent in [0, u], u in [0, gamma]
  double gamma_;
  int n_;
  double crawl_time_ = 0, c_ = 0;
  std::vector<double> v_;     // n + 1 speeds
  std::vector<double> time_;  // time from x_eps to knot i (time_[0] = T)
};

}  // namespace erfinv_stage
