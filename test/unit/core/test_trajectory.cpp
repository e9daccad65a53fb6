// Trajectory, PolynomialSegment and ExposureSegment: continuity, inversion t(x), sampling.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include <boost/math/special_functions/erf.hpp>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/exposure_segment.hpp"
#include "erfinv_stage/core/polynomial_segment.hpp"
#include "erfinv_stage/core/trajectory.hpp"

using namespace erfinv_stage;

namespace {

// A Gaussian-RTD window from docs/MATH.md §4's closed forms, local to this test so the segment
// is checked independently of the profile library.
class TestErfinvProfile : public ExposureProfile {
 public:
  TestErfinvProfile(double tau, double gamma, double delta) : tau_(tau), gamma_(gamma), delta_(delta) {
    A_ = tau / (std::sqrt(2 * M_PI) * delta * std::erf(gamma / (std::sqrt(2.0) * delta)));
  }
  std::string name() const override { return "test_erfinv"; }
  double tau() const override { return tau_; }
  double gamma() const override { return gamma_; }
  double position(double s) const override {
    return std::sqrt(2.0) * delta_ * boost::math::erf_inv(std::sqrt(2 / M_PI) * s / (A_ * delta_));
  }
  double velocity(double s) const override {
    double y = position(s);
    return std::exp(y * y / (2 * delta_ * delta_)) / A_;
  }
  double acceleration(double s) const override {
    double y = position(s);
    return y * std::exp(y * y / (delta_ * delta_)) / (delta_ * delta_ * A_ * A_);
  }
  double time_at(double y) const override {
    return A_ * delta_ * std::sqrt(M_PI / 2) * std::erf(y / (std::sqrt(2.0) * delta_));
  }
  double residence_cdf(double y) const override { return time_at(y) + tau_ / 2; }
  double residence_density(double y) const override { return A_ * std::exp(-y * y / (2 * delta_ * delta_)); }
  double entry_speed() const override { return 1 / residence_density(gamma_); }
  double entry_acceleration() const override { return acceleration(-tau_ / 2); }
  double min_speed() const override { return 1 / A_; }
  double peak_speed() const override { return entry_speed(); }
  double peak_acceleration() const override { return std::fabs(entry_acceleration()); }
  double control_effort() const override { return NAN; }  // not needed here

 private:
  double tau_, gamma_, delta_, A_;
};

}  // namespace

TEST(PolynomialSegment, StateIsTheCubic) {
  PolynomialSegment s(1.0, 2.0, 3.0, 4.0, 5.0, 6.0);
  auto st = s.state(2.0);  // u = 1
  EXPECT_DOUBLE_EQ(st.x, 3 + 4 + 2.5 + 1);
  EXPECT_DOUBLE_EQ(st.v, 4 + 5 + 3);
  EXPECT_DOUBLE_EQ(st.a, 5 + 6);
  EXPECT_DOUBLE_EQ(s.state(-10).t, 1.0);  // clamped
  EXPECT_DOUBLE_EQ(s.state(10).t, 3.0);
  EXPECT_EQ(s.direction(), 1);
}

TEST(PolynomialSegment, RejectsBadInput) {
  EXPECT_THROW(PolynomialSegment(0, -1, 0, 1), InvalidArgument);
  EXPECT_THROW(PolynomialSegment(0, 1, NAN, 1), InvalidArgument);
  EXPECT_THROW(PolynomialSegment(0, 1, 0, INFINITY), InvalidArgument);
  // v = 1 - 2u changes sign at u = 0.5: not monotone.
  EXPECT_THROW(PolynomialSegment(0, 1, 0, 1, -2, 0), InvalidArgument);
  // v = 1 - 4u + 4u^2/2... vertex at u = 1 where v = -1: cubic sign change inside.
  EXPECT_THROW(PolynomialSegment(0, 2, 0, 1, -4, 4), InvalidArgument);
}

TEST(PolynomialSegment, RestHasNoDirection) {
  auto r = PolynomialSegment::rest(2.0, 1.0, 7.0);
  EXPECT_EQ(r.direction(), 0);
  EXPECT_DOUBLE_EQ(r.state(2.5).x, 7.0);
  EXPECT_DOUBLE_EQ(r.time_at(7.0), 2.0);
}

// time_at inverts every kind of segment to <= 1 ns, over random segments of both directions.
TEST(PolynomialSegment, TimeAtInvertsToOneNanosecond) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> U(0, 1);
  int checked = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const double T = 0.001 + 3 * U(rng);
    const int kind = trial % 3;  // 0 linear, 1 quadratic, 2 cubic
    const double sign = (trial % 2) ? 1.0 : -1.0;
    double v0 = 200 * U(rng);
    double a = kind >= 1 ? (U(rng) - 0.5) * 4000 : 0.0;
    double j = kind == 2 ? (U(rng) - 0.5) * 1e5 : 0.0;
    // Keep the speed >= 0 throughout (monotone): v(u) = v0 + a u + j u^2 / 2 at the ends/vertex.
    auto v_at = [&](double u) { return v0 + a * u + j * u * u / 2; };
    double vmin = std::min(v0, v_at(T));
    if (j != 0 && -a / j > 0 && -a / j < T) vmin = std::min(vmin, v_at(-a / j));
    if (vmin < 0) v0 -= vmin;  // lift the speed so it never reverses
    PolynomialSegment seg(10.0, T, 5.0, sign * v0, sign * a, sign * j);
    for (int k = 0; k <= 20; ++k) {
      const double t = 10.0 + T * k / 20.0;
      const auto st = seg.state(t);
      // Skip points where the carriage (nearly) rests: x does not determine t there.
      if (std::fabs(st.v) < 1e-3) continue;
      ASSERT_NEAR(seg.time_at(st.x), t, 1e-9) << "kind " << kind << " trial " << trial;
      ++checked;
    }
  }
  EXPECT_GT(checked, 50000);
}

TEST(PolynomialSegment, ClosedFormPeaksAndEffort) {
  PolynomialSegment s(0, 2, 0, 1, 3, -2);  // a = 3 - 2u, v = 1 + 3u - u^2, vertex u = 1.5
  EXPECT_DOUBLE_EQ(s.peak_acceleration(), 3.0);
  EXPECT_DOUBLE_EQ(s.peak_speed(), 1 + 4.5 - 2.25);
  // integral of (3 - 2u)^2 over [0, 2] = 9*2 - 6*4 + 4*8/3
  EXPECT_NEAR(s.acceleration_squared_integral(), 18 - 24 + 32.0 / 3, 1e-12);
  // The default (quadrature) agrees with the closed form.
  EXPECT_NEAR(s.TrajectorySegment::acceleration_squared_integral(), 18 - 24 + 32.0 / 3, 1e-9);
}

TEST(ExposureSegment, PlacesTheProfileAndInvertsExactly) {
  auto p = std::make_shared<TestErfinvProfile>(0.5, 3.0, 1.528256);
  ExposureSegment seg(p, 1.39, 60.0);
  EXPECT_DOUBLE_EQ(seg.t_begin(), 1.14);
  EXPECT_DOUBLE_EQ(seg.t_end(), 1.64);
  EXPECT_NEAR(seg.state(1.14).x, 57.0, 1e-9);
  EXPECT_NEAR(seg.state(1.64).x, 63.0, 1e-9);
  EXPECT_NEAR(seg.state(1.39).x, 60.0, 1e-12);
  EXPECT_NEAR(seg.state(1.14).v, 50.0, 1e-3);  // delta 1.528256 at v_e = 50 (docs/MATH.md §14)
  EXPECT_NEAR(seg.state(1.39).v, 7.2812, 1e-4);
  for (int k = 1; k < 100; ++k) {
    double t = 1.14 + 0.5 * k / 100;
    EXPECT_NEAR(seg.time_at(seg.state(t).x), t, 1e-9);
  }
  EXPECT_TRUE(seg.in_exposure());
  // The generic quadrature of xddot^2 over the window: docs/MATH.md §14's E = 310.7861.
  EXPECT_NEAR(std::sqrt(seg.TrajectorySegment::acceleration_squared_integral()), 310.7861, 1e-3);
  EXPECT_THROW(ExposureSegment(nullptr, 0, 0), InvalidArgument);
  EXPECT_THROW(ExposureSegment(p, NAN, 0), InvalidArgument);
}

TEST(Trajectory, ChainsSegmentsAndSamplesBothEnds) {
  auto p = std::make_shared<TestErfinvProfile>(0.5, 3.0, 1.528256);
  const double v = p->entry_speed();
  std::vector<std::shared_ptr<const TrajectorySegment>> segs;
  segs.push_back(std::make_shared<PolynomialSegment>(0.0, 1.0, 56.0, v - 1.0, 0.0, 0.0));
  // Break continuity deliberately in speed; the trajectory only demands joined times.
  segs.push_back(std::make_shared<ExposureSegment>(p, 1.25, 60.0));
  Trajectory tr(segs);
  EXPECT_DOUBLE_EQ(tr.t_begin(), 0.0);
  EXPECT_DOUBLE_EQ(tr.t_end(), 1.5);
  EXPECT_NEAR(tr.state(1.25).x, 60.0, 1e-12);
  EXPECT_DOUBLE_EQ(tr.state(-1).t, 0.0);
  EXPECT_DOUBLE_EQ(tr.state(9).t, 1.5);
  auto samples = tr.sample(0.1);
  ASSERT_EQ(samples.size(), 16u);
  EXPECT_DOUBLE_EQ(samples.front().t, 0.0);
  EXPECT_DOUBLE_EQ(samples.back().t, 1.5);
  auto odd = tr.sample(0.4);  // 0, 0.4, 0.8, 1.2, then the end point 1.5
  ASSERT_EQ(odd.size(), 5u);
  EXPECT_DOUBLE_EQ(odd.back().t, 1.5);
  EXPECT_THROW(tr.sample(0), InvalidArgument);
  EXPECT_THROW(tr.sample(NAN), InvalidArgument);
  EXPECT_THROW(tr.sample(1e-12), InvalidArgument);  // 1.5e12 samples: refused
}

TEST(Trajectory, RejectsGapsAndNulls) {
  std::vector<std::shared_ptr<const TrajectorySegment>> segs;
  segs.push_back(std::make_shared<PolynomialSegment>(0.0, 1.0, 0.0, 1.0));
  segs.push_back(std::make_shared<PolynomialSegment>(1.1, 1.0, 1.0, 1.0));
  EXPECT_THROW(Trajectory{segs}, InvalidArgument);
  segs[1] = nullptr;
  EXPECT_THROW(Trajectory{segs}, InvalidArgument);
  Trajectory empty;
  EXPECT_THROW(empty.state(0), InvalidArgument);
  EXPECT_THROW(empty.sample(0.1), InvalidArgument);
}
