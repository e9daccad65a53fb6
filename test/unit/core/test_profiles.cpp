// Exposure profiles: docs/MATH.md values, endpoints, inverses, derivatives, RTD mass, E in closed
// form against quadrature, the general engine against the closed forms, and bad input.
#include <gtest/gtest.h>

#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <boost/math/quadrature/tanh_sinh.hpp>

#include <cmath>
#include <memory>
#include <random>
#include <string>

#include "dawson.hpp"
#include "dwell_profile.hpp"
#include "erfinv_profile.hpp"
#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/exposure_profile.hpp"
#include "erfinv_stage/core/profile_factory.hpp"
#include "rtd_shape_profile.hpp"

using namespace erfinv_stage;

namespace {

std::unique_ptr<ExposureProfile> make(const std::string& name, double v_e = 50, double gamma = 3,
                                      double tau = 0.5) {
  ProfileSpec s;
  s.name = name;
  s.gamma = gamma;
  s.tau = tau;
  s.entry_speed = v_e;
  return make_profile(s);
}

// Adaptive Gauss-Kronrod, split at the given interior points (kinks, rests).
template <class F>
double quad(F f, double a, double b, std::vector<double> cuts = {}) {
  cuts.insert(cuts.begin(), a);
  cuts.push_back(b);
  double sum = 0;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i)
    if (cuts[i + 1] > cuts[i])
      sum += boost::math::quadrature::gauss_kronrod<double, 31>::integrate(f, cuts[i], cuts[i + 1], 8, 1e-11);
  return sum;
}

// E from quadrature of xddot^2 over the window's time.
double effort_by_quadrature(const ExposureProfile& p) {
  std::vector<double> cuts{0.0};
  if (auto d = dynamic_cast<const DwellProfile*>(&p)) cuts = {-d->dwell_time() / 2, 0.0, d->dwell_time() / 2};
  return std::sqrt(quad([&](double s) { return std::pow(p.acceleration(s), 2); }, -p.tau() / 2,
                        p.tau() / 2, cuts));
}

// The RTD's continuous part integrated over the window (tanh-sinh copes with the 1/sqrt spikes).
double rtd_mass(const ExposureProfile& p) {
  boost::math::quadrature::tanh_sinh<double> ts;
  const auto f = [&](double y) { return p.residence_density(y); };
  return ts.integrate(f, -p.gamma(), 0.0) + ts.integrate(f, 0.0, p.gamma());
}

const std::vector<std::string> kAnalyticNames = {"linear", "parabolic", "erfinv", "dwell",
                                                 "uniform", "gaussian", "parabolic_rtd"};

}  // namespace

TEST(Profiles, NamesAreTheFactoryNames) {
  for (const auto& n : profile_names()) {
    ProfileSpec s;
    s.name = n;
    s.entry_speed = 50;
    if (n == "table" || n == "optimal") s.table_y = {-3, 0, 3}, s.table_value = {1, 2, 1};
    EXPECT_EQ(make_profile(s)->name(), n);
  }
}

TEST(Profiles, ErfinvMatchesMathMdTable) {
  struct Row { double gamma, v_e, delta, a, inv_a, e, accel; };
  const Row rows[] = {
      {3, 15, 3.705629, 0.092519, 10.8086, 14.9833, -49.16},
      {3, 25, 2.085505, 0.112564, 8.8838, 75.7067, -431.10},
      {3, 50, 1.528256, 0.137340, 7.2812, 310.7861, -3211.21},
      {3, 100, 1.274788, 0.159440, 6.2719, 1072.7954, -18460.57},
      {2, 50, 0.908308, 0.225857, 4.4276, 432.2405, -6060.43},
      {5, 50, 3.130463, 0.071612, 13.9641, 189.1242, -1275.54},
  };
  for (const auto& r : rows) {
    SCOPED_TRACE(testing::Message() << "gamma " << r.gamma << " v_e " << r.v_e);
    for (const char* name : {"erfinv", "gaussian"}) {
      SCOPED_TRACE(name);
      const auto p = make(name, r.v_e, r.gamma);
      EXPECT_NEAR(p->delta(), r.delta, 5e-7);
      EXPECT_NEAR(p->amplitude(), r.a, 5e-7);
      EXPECT_NEAR(1 / p->amplitude(), r.inv_a, 5e-5);
      EXPECT_NEAR(p->min_speed(), r.inv_a, 5e-5);
      EXPECT_NEAR(p->control_effort(), r.e, 5e-5);
      EXPECT_NEAR(p->entry_acceleration(), r.accel, 5e-3);
      EXPECT_NEAR(p->acceleration(-0.25), r.accel, 5e-3);
      EXPECT_NEAR(p->peak_acceleration(), -r.accel, 5e-3);
      EXPECT_NEAR(p->entry_speed(), r.v_e, 1e-9 * r.v_e);
      EXPECT_NEAR(p->peak_speed(), r.v_e, 1e-9 * r.v_e);
    }
  }
}

TEST(Profiles, LinearParabolicDwellFormulas) {
  const auto lin = make("linear");
  EXPECT_DOUBLE_EQ(lin->entry_speed(), 12);
  EXPECT_DOUBLE_EQ(lin->position(0.1), 1.2);
  EXPECT_DOUBLE_EQ(lin->residence_density(1), 0.5 / 6);
  EXPECT_EQ(lin->control_effort(), 0);

  const auto par = make("parabolic");  // k = 4 gamma / tau^2 = 48
  EXPECT_DOUBLE_EQ(par->entry_speed(), 24);
  EXPECT_DOUBLE_EQ(par->position(-0.1), -0.48);
  EXPECT_DOUBLE_EQ(par->velocity(0.1), 9.6);
  EXPECT_DOUBLE_EQ(par->acceleration(-0.1), -96);
  EXPECT_DOUBLE_EQ(par->acceleration(0.1), 96);
  EXPECT_DOUBLE_EQ(par->residence_density(0.48), 1 / (2 * std::sqrt(48 * 0.48)));
  EXPECT_DOUBLE_EQ(par->min_speed(), 0);
  EXPECT_NEAR(par->control_effort(), 96 * std::sqrt(0.5), 1e-12);
  EXPECT_TRUE(std::isinf(par->residence_density(0)));

  // dwell at v_e = 50: d = 2500/6, braking 0.12 s, rest 0.26 s.
  const auto dw = make("dwell", 50);
  const auto& d = dynamic_cast<const DwellProfile&>(*dw);
  EXPECT_NEAR(d.dwell_time(), 0.26, 1e-15);
  EXPECT_NEAR(dw->entry_acceleration(), -2500.0 / 6, 1e-10);
  EXPECT_DOUBLE_EQ(dw->position(0.1), 0);
  EXPECT_DOUBLE_EQ(dw->velocity(0.12), 0);
  EXPECT_NEAR(dw->position(-0.25 + 0.06), -3 + 50 * 0.06 - 2500.0 / 12 * 0.0036, 1e-12);
  EXPECT_NEAR(dw->time_at(0), -0.13, 1e-15);
  EXPECT_NEAR(dw->residence_cdf(-1e-300), 0.12, 1e-12);
  EXPECT_NEAR(dw->residence_cdf(0), 0.38, 1e-15);  // the rest counted at y = 0
  EXPECT_NEAR(dw->control_effort(), 2500.0 / 6 * std::sqrt(0.24), 1e-9);
}

TEST(Profiles, DwellAtItsMinimumSpeedIsTheParabolicProfile) {
  const auto dw = make("dwell", 24), par = make("parabolic");
  for (double s = -0.25; s <= 0.25; s += 0.01) {
    EXPECT_NEAR(dw->position(s), par->position(s), 1e-12);
    EXPECT_NEAR(dw->velocity(s), par->velocity(s), 1e-10);
  }
  EXPECT_NEAR(dw->control_effort(), par->control_effort(), 1e-9);
}

TEST(Profiles, EndpointsAndInverse) {
  for (const auto& name : kAnalyticNames) {
    for (double v_e : {25.0, 50.0, 100.0}) {
      SCOPED_TRACE(name + " v_e " + std::to_string(v_e));
      const auto p = make(name, v_e);
      const double h = p->tau() / 2, g = p->gamma();
      EXPECT_NEAR(p->position(-h), -g, 1e-12);
      EXPECT_NEAR(p->position(h), g, 1e-12);
      EXPECT_NEAR(p->time_at(-g), -h, 1e-12);
      EXPECT_NEAR(p->time_at(g), h, 1e-12);
      EXPECT_NEAR(p->residence_cdf(-g), 0, 1e-12);
      EXPECT_NEAR(p->residence_cdf(g), p->tau(), 1e-12);
      EXPECT_NEAR(p->position(-10), -g, 1e-12);  // clamped outside the window
      EXPECT_NEAR(p->velocity(-h), p->entry_speed(), 1e-9 * p->entry_speed());
      EXPECT_NEAR(p->velocity(h), p->entry_speed(), 1e-9 * p->entry_speed());
      for (int k = 1; k < 200; ++k) {
        const double y = -g + 2 * g * k / 200.0;
        if (std::fabs(y) < 1e-12) continue;
        // x(t(x)) = x: relative to the window, and in time where the motion is fast.
        EXPECT_NEAR(p->position(p->time_at(y)), y, 1e-11 * g) << "y " << y;
        const double s = -h + p->tau() * k / 200.0;
        const double y_s = p->position(s);
        if (p->velocity(s) > 0) {
          EXPECT_NEAR(p->time_at(y_s), s, 1e-12 * p->tau()) << "s " << s;
        }
      }
    }
  }
}

TEST(Profiles, VelocityAndAccelerationAreDerivatives) {
  for (const auto& name : kAnalyticNames) {
    SCOPED_TRACE(name);
    const auto p = make(name, 50);
    const double e = 1e-6;
    for (double s : {-0.24, -0.2, -0.17, -0.05, 0.03, 0.11, 0.23}) {
      if (std::fabs(s) < 2 * e) continue;
      const double dv = (p->position(s + e) - p->position(s - e)) / (2 * e);
      EXPECT_NEAR(p->velocity(s), dv, 1e-5 * std::max(1.0, std::fabs(dv))) << s;
      const double da = (p->velocity(s + e) - p->velocity(s - e)) / (2 * e);
      EXPECT_NEAR(p->acceleration(s), da, 2e-4 * std::max(1.0, std::fabs(da))) << s;
    }
    // The RTD is 1 / speed.
    for (double y : {-2.9, -1.0, 0.5, 2.0})
      EXPECT_NEAR(p->residence_density(y) * p->velocity(p->time_at(y)), 1, 1e-9) << y;
  }
}

TEST(Profiles, RtdIntegratesToTau) {
  for (const auto& name : kAnalyticNames) {
    SCOPED_TRACE(name);
    const auto p = make(name, 50);
    const double rest = name == "dwell" ? dynamic_cast<const DwellProfile&>(*p).dwell_time() : 0;
    EXPECT_NEAR(rtd_mass(*p) + rest, p->tau(), 1e-9);
    // residence_cdf is the RTD's integral.
    for (double y : {-2.5, -0.7, 1.3}) {
      boost::math::quadrature::tanh_sinh<double> ts;  // split at the spike at y = 0
      const auto f = [&](double z) { return p->residence_density(z); };
      const double m = y < 0 ? ts.integrate(f, -p->gamma(), y)
                             : ts.integrate(f, -p->gamma(), 0.0) + ts.integrate(f, 0.0, y);
      EXPECT_NEAR(p->residence_cdf(y), m + (y >= 0 ? rest : 0), 1e-9) << y;
    }
  }
}

TEST(Profiles, ControlEffortClosedFormAgainstQuadrature) {
  for (const auto& name : kAnalyticNames) {
    for (double v_e : {25.0, 50.0, 100.0}) {
      SCOPED_TRACE(name + " v_e " + std::to_string(v_e));
      const auto p = make(name, v_e);
      const double q = effort_by_quadrature(*p);
      EXPECT_NEAR(p->control_effort(), q, 1e-7 * std::max(1.0, q));
    }
  }
}

TEST(Profiles, PropertyErfinvEffortAgainstQuadrature) {
  // Random windows from just above 2 gamma / tau (where x - D(x) would cancel) to 1e4 mm/s.
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 300; ++i) {
    const double gamma = 0.3 + 10 * unit(rng), tau = 0.05 + 2 * unit(rng);
    const double v0 = 2 * gamma / tau;
    const double v_e = std::min(1e4, v0 * (1 + std::exp(std::log(1e-5) + unit(rng) * std::log(1e6))));
    const auto p = make("erfinv", v_e, gamma, tau);
    const double q = effort_by_quadrature(*p);
    ASSERT_NEAR(p->control_effort(), q, 1e-7 * q) << gamma << " " << tau << " " << v_e;
  }
}

TEST(Profiles, DawsonFunction) {
  // Against quadrature of its definition, across the series / asymptotic switch.
  for (double x : {1e-3, 0.1, 0.49, 0.5, 0.924, 1.5, 3.0, 6.99, 7.0, 7.01, 9.0}) {
    // exp(t^2 - x^2) in w = x - t: exp(-w (2x - w)), smooth on [0, x].
    const double q = boost::math::quadrature::gauss_kronrod<double, 61>::integrate(
        [x](double w) { return std::exp(-w * (2 * x - w)); }, 0.0, x, 15, 1e-15);
    EXPECT_NEAR(dawson(x), q, 1e-14 * q) << x;
    EXPECT_NEAR(dawson(-x), -q, 1e-14 * q) << x;
  }
  EXPECT_NEAR(dawson(0.9241388730), 0.5410442246, 1e-10);  // its maximum (A&S 7.1.17)
  const double big = 30, r = 1 / (2 * big * big);  // 5 asymptotic terms: relative 1e-13
  EXPECT_NEAR(dawson(big), (1 + r + 3 * r * r + 15 * r * r * r + 105 * r * r * r * r) / (2 * big),
              1e-12 * dawson(big));
  EXPECT_NEAR(x_minus_dawson(1e-3), 2e-9 / 3 - 4e-15 / 15 + 8e-21 / 105, 1e-24);
  EXPECT_NEAR(x_minus_dawson(0.4999), 0.4999 - dawson(0.4999), 1e-15);
}

TEST(Profiles, ErfinvKeepsDigitsNearTheEdges) {
  // dt = 1e-9 s inside the entry the carriage is v_e dt + a_e dt^2 / 2 from -gamma (relative
  // 1e-6; the next term is O(dt^3)): erfc_inv keeps these digits where erf_inv would not.
  for (double v_e : {12.0001, 50.0, 1e4}) {
    const auto p = make("erfinv", v_e);
    const double dt = 1e-9, dy = p->position(-0.25 + dt) + 3;
    const double expected = v_e * dt + p->entry_acceleration() * dt * dt / 2;
    EXPECT_NEAR(dy, expected, 1e-6 * expected) << v_e;
  }
  // A narrow Gaussian (u = gamma / (sqrt2 delta) = 8, erf(u) == 1 in double): the end points
  // still land exactly on -+gamma, which erf_inv(+-1) = -+inf could not.
  for (double u : {6.0, 8.0, 20.0}) {
    ProfileSpec sp;
    sp.delta = 3 / (std::sqrt(2.0) * u);
    const auto p = make_profile(sp);
    EXPECT_NEAR(p->position(-0.25), -3, 1e-12) << u;
    EXPECT_NEAR(p->position(0.25), 3, 1e-12) << u;
    EXPECT_NEAR(p->position(0.25 - 1e-6), p->position(0.25 - 2e-6), 1.0) << u;
    EXPECT_TRUE(std::isfinite(p->velocity(0.25))) << u;
  }
}

TEST(Profiles, EngineReproducesTheClosedForms) {
  // uniform = linear, gaussian = erfinv, parabolic_rtd = its cubic t(y), table tent = its quadratic.
  const auto lin = make("linear"), uni = make("uniform");
  const auto erf = make("erfinv", 50), gau = make("gaussian", 50);
  const auto prt = make("parabolic_rtd", 50);
  ProfileSpec tent;
  tent.name = "table";
  tent.table_y = {0, 3};  // half table, mirrored: f = 2 - |y|/3
  tent.table_value = {2, 1};
  const auto tab = make_profile(tent);
  const double b = 3 * (0.5 - 6.0 / 50) / (4 * 27), c = 1.0 / 50 + 9 * b;
  const double tent_scale = 0.5 / 9.0;  // integral of 2 - |y|/3 over [-3, 3] is 9
  for (int k = 0; k <= 100; ++k) {
    const double y = -3 + 6 * k / 100.0, s = -0.25 + 0.5 * k / 100.0;
    EXPECT_NEAR(uni->position(s), lin->position(s), 1e-13);
    EXPECT_NEAR(gau->position(s), erf->position(s), 1e-12);
    EXPECT_NEAR(gau->velocity(s), erf->velocity(s), 1e-9);
    EXPECT_NEAR(gau->acceleration(s), erf->acceleration(s), 1e-7);
    EXPECT_NEAR(gau->time_at(y), erf->time_at(y), 1e-14);
    EXPECT_NEAR(prt->residence_cdf(y), c * (y + 3) - b * (y * y * y + 27) / 3, 1e-14);
    const double f_int = y < 0 ? 2 * (y + 3) + (y * y - 9) / 6 : 4.5 + 2 * y - y * y / 6;
    EXPECT_NEAR(tab->residence_cdf(y), tent_scale * f_int, 1e-14);
  }
  EXPECT_NEAR(prt->entry_speed(), 50, 1e-10);
  EXPECT_NEAR(prt->min_speed(), 1 / c, 1e-10);
  EXPECT_NEAR(prt->entry_acceleration(), -(2 * b * 3) * 50 * 50 * 50, 1e-7);
  EXPECT_NEAR(tab->entry_speed(), 1 / tent_scale, 1e-10);
  EXPECT_NEAR(tab->min_speed(), 1 / (2 * tent_scale), 1e-10);
  EXPECT_NEAR(tab->peak_acceleration(), (1.0 / 3) / (tent_scale * tent_scale), 1e-6);
  EXPECT_NEAR(tab->control_effort(), effort_by_quadrature(*tab), 1e-7 * tab->control_effort());
  EXPECT_NEAR(gau->amplitude(), erf->amplitude(), 1e-13);
  // parabolic_rtd below 2 gamma/tau inverts (fastest at x_eps) and stays valid while c > 0.
  const auto slow = make("parabolic_rtd", 10);
  EXPECT_NEAR(slow->entry_speed(), 10, 1e-10);
  EXPECT_GT(slow->peak_speed(), 10);
}

// The designed profile's shape: constant acceleration between samples, closed-form integrals.
TEST(Profiles, AccelerationTableHasConstantAccelerationBetweenSamples) {
  // Half table: cruise at 40 mm/s from 3 to 2 mm, brake at a constant rate to 10 mm/s at 0.5 mm,
  // crawl at 10 mm/s over [0, 0.5]. Speeds v at the samples (tau_r = 1/v).
  ProfileSpec spec;
  spec.name = "optimal";
  spec.gamma = 3;
  spec.table_y = {0, 0.5, 2, 3};
  const std::vector<double> v = {10, 10, 40, 40};
  for (double x : v) spec.table_value.push_back(1 / x);
  // The time of that motion over the half window sets tau: the engine then has scale 1.
  const double half = 0.5 / 10 + 2 * 1.5 / (10 + 40) + 1.0 / 40;
  spec.tau = 2 * half;
  const auto p = make_profile(spec);
  const double a = (40.0 * 40 - 10.0 * 10) / (2 * 1.5);  // v^2 = v0^2 + 2 a y
  EXPECT_NEAR(p->entry_speed(), 40, 1e-9);
  EXPECT_NEAR(p->min_speed(), 10, 1e-9);
  EXPECT_NEAR(p->peak_speed(), 40, 1e-9);
  EXPECT_NEAR(p->peak_acceleration(), a, 1e-6 * a);
  EXPECT_NEAR(p->entry_acceleration(), 0, 1e-9);
  const double t_brake_start = -spec.tau / 2 + 1.0 / 40;  // reaches y = -2 at this time
  // E^2 = a^2 times the braking time (twice): 2 (40 - 10) / a.
  EXPECT_NEAR(p->control_effort(), a * std::sqrt(2 * 30 / a), 1e-9 * p->control_effort());
  // Quadrature of xddot^2 over the time, cut at the samples' times (the acceleration jumps).
  const double cuts[] = {t_brake_start, t_brake_start + 30 / a};
  const double e2 = quad([&](double s) { return std::pow(p->acceleration(s), 2); }, -spec.tau / 2,
                         spec.tau / 2, {cuts[0], cuts[1], -cuts[1], -cuts[0]});
  EXPECT_NEAR(p->control_effort(), std::sqrt(e2), 1e-6 * p->control_effort());
  // Closed-form time: y(s) on the braking segment is a parabola in s.
  for (double dt : {0.0, 0.01, 0.02, 0.03}) {
    const double s = t_brake_start + dt;
    EXPECT_NEAR(p->position(s), -2 + 40 * dt - a * dt * dt / 2, 1e-12);
    EXPECT_NEAR(p->velocity(s), 40 - a * dt, 1e-9);
    EXPECT_NEAR(p->acceleration(s), -a, 1e-6 * a);
    EXPECT_NEAR(p->time_at(p->position(s)), s, 1e-12);
  }
  EXPECT_NEAR(p->residence_cdf(3), spec.tau, 1e-14);
  EXPECT_NEAR(rtd_mass(*p), spec.tau, 1e-9);
}

// A near-rest at x_eps (a crawl plateau far narrower than a pixel) is what the optimiser uses
// for a stop: braking at v_e^2 / (2 gamma) to it is the dwell profile, and the engine keeps it
// exact (closed-form integrals, no quadrature across the sqrt-like edge of the plateau).
TEST(Profiles, AccelerationTableWithACrawlIsTheDwellProfile) {
  const double v_e = 50, gamma = 3, tau = 0.5, crawl = 1e-3;
  const auto dwell = make("dwell", v_e);
  // The crawl lasts the rest of tau after braking from v_e to it over [c, gamma], and spans
  // [-c, c] at the crawl speed: c = crawl * rest / 2 (a fixed point, two rounds suffice).
  double rest = tau - 4 * gamma / v_e, c = 0;  // dwell's T to start
  for (int k = 0; k < 3; ++k) {
    c = crawl * rest / 2;
    rest = tau - 4 * (gamma - c) / (v_e + crawl);
  }
  ProfileSpec spec;
  spec.name = "optimal";
  spec.tau = tau;
  spec.gamma = gamma;
  spec.table_y = {0, c, gamma};
  spec.table_value = {1 / crawl, 1 / crawl, 1 / v_e};
  const auto p = make_profile(spec);
  EXPECT_NEAR(p->entry_speed(), v_e, 1e-9);
  EXPECT_NEAR(p->min_speed(), crawl, 1e-12);
  EXPECT_NEAR(p->peak_acceleration(), (v_e * v_e - crawl * crawl) / (2 * (gamma - c)), 1e-9);
  // Against dwell: the crawl's width and speed are O(1e-5) of the window's.
  EXPECT_NEAR(p->peak_acceleration(), dwell->peak_acceleration(), 1e-4 * 417);
  for (double y : {-3.0, -2.0, -0.5, -0.01, 0.01, 0.5, 2.0})
    EXPECT_NEAR(p->residence_cdf(y), dwell->residence_cdf(y), 5e-5) << "y " << y;
  for (double s : {-0.25, -0.2, -0.15, -0.13, 0.13, 0.2})
    EXPECT_NEAR(p->position(s), dwell->position(s), 2e-4) << "s " << s;
  EXPECT_NEAR(p->control_effort(), dwell->control_effort(), 1e-4 * dwell->control_effort());
}

TEST(Profiles, PropertyRandomErfinvWindows) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> lg(std::log(0.3), std::log(15.0)), lt(std::log(0.02), std::log(3.0)),
      unit(0.0, 1.0);
  for (int i = 0; i < 3000; ++i) {
    const double gamma = std::exp(lg(rng)), tau = std::exp(lt(rng));
    const double v0 = 2 * gamma / tau;
    const double v_e = v0 * (1 + std::exp(std::log(1e-5) + unit(rng) * std::log(1e8)));
    const auto p = make("erfinv", v_e, gamma, tau);
    ASSERT_NEAR(p->entry_speed(), v_e, 1e-9 * v_e);
    ASSERT_NEAR(p->position(-tau / 2), -gamma, 1e-12 * gamma);
    ASSERT_NEAR(p->position(tau / 2), gamma, 1e-12 * gamma);
    const double y = gamma * (2 * unit(rng) - 1);
    ASSERT_NEAR(p->position(p->time_at(y)), y, 1e-10 * gamma);
    const double s = tau * (unit(rng) - 0.5);
    ASSERT_NEAR(p->time_at(p->position(s)), s, 1e-12 * tau);
    ASSERT_GE(p->velocity(s), p->min_speed() * (1 - 1e-12));
    ASSERT_LE(p->velocity(s), v_e * (1 + 1e-12));
  }
}

TEST(Profiles, PropertyRandomEngineWindows) {
  // The engine inverts t(y) to < 1e-12 s relative for random shapes and parameters.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const char* names[] = {"gaussian", "parabolic_rtd", "uniform", "table", "optimal"};
  for (int i = 0; i < 500; ++i) {
    ProfileSpec sp;
    sp.name = names[i % 5];
    sp.gamma = 0.3 + 10 * unit(rng);
    sp.tau = 0.05 + 2 * unit(rng);
    sp.entry_speed = 2 * sp.gamma / sp.tau * (1.001 + 20 * unit(rng));
    if (sp.name == "table" || sp.name == "optimal") {
      const int n = 2 + static_cast<int>(unit(rng) * 20);
      for (int k = 0; k <= n; ++k) {
        sp.table_y.push_back(sp.gamma * k / n);
        sp.table_value.push_back(0.05 + unit(rng));
      }
    }
    const auto p = make_profile(sp);
    SCOPED_TRACE(sp.name);
    for (int k = 0; k < 10; ++k) {
      const double s = sp.tau * (unit(rng) - 0.5);
      ASSERT_NEAR(p->time_at(p->position(s)), s, 1e-12 * sp.tau);
    }
    ASSERT_NEAR(p->residence_cdf(sp.gamma), sp.tau, 1e-13 * sp.tau);
    ASSERT_NEAR(p->position(sp.tau / 2), sp.gamma, 1e-12 * sp.gamma);
    ASSERT_GE(p->peak_speed(), p->entry_speed() * (1 - 1e-12));
  }
}

TEST(Profiles, BadInput) {
  auto expect_bad = [](ProfileSpec s, const std::string& parameter) {
    try {
      make_profile(s);
      ADD_FAILURE() << "no throw for " << parameter;
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(e.parameter(), parameter) << e.what();
    }
  };
  ProfileSpec s;
  s.entry_speed = 50;
  for (double bad : {0.0, -1.0, double(NAN), double(INFINITY)}) {
    ProfileSpec t = s;
    t.tau = bad;
    expect_bad(t, "tau");
    t = s;
    t.gamma = bad;
    expect_bad(t, "gamma");
  }
  ProfileSpec t = s;
  t.entry_speed = NAN;
  expect_bad(t, "entry_speed");
  t.entry_speed = -5;
  expect_bad(t, "entry_speed");
  t.entry_speed = 12;  // = 2 gamma / tau
  expect_bad(t, "entry_speed");
  try {
    make_profile(t);
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("12 mm/s"), std::string::npos) << e.what();
    EXPECT_DOUBLE_EQ(e.nearest_feasible(), 12);
  }
  t.entry_speed = 0;  // neither entry speed nor delta
  expect_bad(t, "entry_speed");
  t.delta = 1.0;
  EXPECT_NO_THROW(make_profile(t));
  t.entry_speed = 50;  // conflicts with delta = 1
  expect_bad(t, "entry_speed");
  t.entry_speed = 0;
  t.delta = 0.05;  // entry speed would overflow
  expect_bad(t, "delta");
  t.delta = NAN;
  expect_bad(t, "delta");
  ProfileSpec d = s;
  d.name = "dwell";
  d.entry_speed = 23.9;  // < 4 gamma / tau = 24
  expect_bad(d, "entry_speed");
  d.entry_speed = 0;
  expect_bad(d, "entry_speed");
  ProfileSpec pr = s;
  pr.name = "parabolic_rtd";
  pr.entry_speed = 4;  // = 2 gamma / (3 tau)
  expect_bad(pr, "entry_speed");
  ProfileSpec u = s;
  u.name = "erfinv2";
  expect_bad(u, "profile");
  try {
    make_profile(u);
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("'erfinv2'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("erfinv, "), std::string::npos) << e.what();
  }
  ProfileSpec tb = s;
  tb.name = "table";
  expect_bad(tb, "table_y size");
  tb.table_y = {-3, 0, 3};
  tb.table_value = {1, 2};
  expect_bad(tb, "table_value size");
  tb.table_value = {1, 0, 1};
  expect_bad(tb, "table_value[1]");
  tb.table_value = {1, 2, 1.5};
  expect_bad(tb, "table_value[0]");  // not symmetric
  tb.table_value = {1, 2, 1};
  tb.table_y = {-3, 0, 2};
  expect_bad(tb, "table_y[2]");  // does not reach gamma
  tb.table_y = {-2, 0, 3};
  expect_bad(tb, "table_y[0]");
  tb.table_y = {-3, -3, 3};
  expect_bad(tb, "table_y[1]");
  tb.table_y = {-3, NAN, 3};
  expect_bad(tb, "table_y[1]");
  // NaN times and positions are refused by every profile.
  const auto p = make("erfinv");
  EXPECT_THROW(p->position(NAN), InvalidArgument);
  EXPECT_THROW(p->time_at(NAN), InvalidArgument);
  EXPECT_THROW(make("gaussian")->residence_cdf(NAN), InvalidArgument);
}

// Fuzz finding (fuzz_plan_request, a timeout): gamma 4.3e307 made the first cell edge
// gamma * -256 = -inf, and Brent's method on that cell never returned. Now the profile is
// refused (its scale underflows), quickly.
TEST(RtdShapeProfile, HugeGammaIsRefusedNotAHang) {
  for (const char* name : {"uniform", "parabolic_rtd"}) {
    ProfileSpec spec;
    spec.name = name;
    spec.tau = 0.5;
    spec.gamma = 4.3411196525498587e+307;
    spec.entry_speed = 50;
    EXPECT_THROW(make_profile(spec), InvalidArgument) << name;
  }
}
