// PSF: docs/MATH.md peaks, exact CDF differencing, the 2-D kernel (against an independent clipping
// of the line for the box profile), exact against sampled, validation and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "dwell_profile.hpp"
#include "erfinv_stage/core/profile_factory.hpp"
#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "psf_raster.hpp"

using namespace erfinv_stage;

namespace {

std::unique_ptr<ExposureProfile> make(const std::string& name, double v_e = 50, double gamma = 3) {
  ProfileSpec s;
  s.name = name;
  s.gamma = gamma;
  s.entry_speed = v_e;
  return make_profile(s);
}

double l1(const cv::Mat& a, const cv::Mat& b) { return cv::norm(a, b, cv::NORM_L1); }

// Length of the segment p0 + t (p1 - p0), t in [0, 1], inside the box (Liang-Barsky).
double clipped_length(double x0, double y0, double x1, double y1, double xmin, double xmax,
                      double ymin, double ymax) {
  double t0 = 0, t1 = 1;
  const double dx = x1 - x0, dy = y1 - y0;
  const double p[4] = {-dx, dx, -dy, dy}, q[4] = {x0 - xmin, xmax - x0, y0 - ymin, ymax - y0};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0) {
      if (q[i] < 0) return 0;
    } else {
      const double r = q[i] / p[i];
      if (p[i] < 0) t0 = std::max(t0, r);
      else t1 = std::min(t1, r);
    }
  }
  return t1 > t0 ? (t1 - t0) * std::hypot(dx, dy) : 0;
}

const std::vector<std::string> kNames = {"linear", "parabolic", "erfinv", "dwell",
                                         "uniform", "gaussian", "parabolic_rtd"};

}  // namespace

TEST(Psf, MathMdReferencePeaks) {
  const Psf e = psf_from_profile(*make("erfinv"), 8.0);
  const Psf b = psf_from_profile(*make("linear"), 8.0);
  ASSERT_EQ(e.kernel.rows, 1);
  ASSERT_EQ(e.kernel.cols, 49);  // pixel centres -24..24, the edge pixels half covered
  double emax, bmax;
  cv::minMaxLoc(e.kernel, nullptr, &emax);
  cv::minMaxLoc(b.kernel, nullptr, &bmax);
  EXPECT_NEAR(emax, 0.03433, 5e-6);
  EXPECT_NEAR(bmax, 0.02083, 5e-6);
  EXPECT_EQ(e.kernel.at<float>(0, 24), static_cast<float>(emax));  // centred on x_eps
  EXPECT_NEAR(b.kernel.at<float>(0, 0), 0.02083 / 2, 5e-6);
  EXPECT_EQ(e.source, PsfSource::Expected);
  EXPECT_EQ(e.px_per_mm, 8.0);
}

TEST(Psf, ExactCdfDifferencingSumsToOneOddAndCentred) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const auto& name : kNames) {
    for (int trial = 0; trial < 20; ++trial) {
      const auto p = make(name, 30 + 70 * unit(rng), 0.5 + 4 * unit(rng));
      const double ppm = 0.5 + 20 * unit(rng);
      const Psf psf = psf_from_profile(*p, ppm);
      ASSERT_EQ(psf.kernel.type(), CV_32F);
      ASSERT_EQ(psf.kernel.rows, 1);
      ASSERT_EQ(psf.kernel.cols % 2, 1);
      const int c = (psf.kernel.cols - 1) / 2;
      EXPECT_GE((c + 0.5) / ppm, p->gamma());      // covers the window
      EXPECT_LT((c - 0.5) / ppm, p->gamma());      // and no more than that
      EXPECT_NEAR(cv::sum(psf.kernel)[0], 1, 1e-6);
      EXPECT_NO_THROW(validate_psf(psf.kernel));
      for (int k = 0; k < psf.kernel.cols; ++k) {
        const double lo = (k - c - 0.5) / ppm, hi = (k - c + 0.5) / ppm;
        const double expect = (p->residence_cdf(hi) - p->residence_cdf(lo)) / p->tau();
        EXPECT_NEAR(psf.kernel.at<float>(0, k), expect, 1e-7) << name << " k " << k;
        EXPECT_NEAR(psf.kernel.at<float>(0, k), psf.kernel.at<float>(0, psf.kernel.cols - 1 - k), 1e-7);
      }
    }
  }
}

TEST(Psf, DwellIsAlmostADirac) {
  const auto p = make("dwell", 50);
  const Psf psf = psf_from_profile(*p, 8.0);
  const double rest = dynamic_cast<const DwellProfile&>(*p).dwell_time() / p->tau();
  EXPECT_GT(psf.kernel.at<float>(0, 24), rest);
  EXPECT_LT(psf.kernel.at<float>(0, 24), 1.0);
}

TEST(Psf, TwoDimensionalKernelOrientation) {
  const auto p = make("erfinv");
  const Psf row = psf_from_profile(*p, 4.0);
  EXPECT_EQ(l1(psf_from_profile(*p, 4.0, 0.0).kernel, row.kernel), 0);
  EXPECT_EQ(l1(psf_from_profile(*p, 4.0, 360.0).kernel, row.kernel), 0);
  const Psf col = psf_from_profile(*p, 4.0, 90.0);
  ASSERT_EQ(col.kernel.cols, 1);
  EXPECT_EQ(l1(col.kernel, row.kernel.t()), 0);
  cv::Mat flipped;
  cv::flip(row.kernel, flipped, 1);
  EXPECT_EQ(l1(psf_from_profile(*p, 4.0, 180.0).kernel, flipped), 0);
  EXPECT_EQ(l1(psf_from_profile(*p, 4.0, -90.0).kernel, flipped.t()), 0);
  EXPECT_EQ(psf_from_profile(*p, 4.0, 90.0).angle_deg, 90.0);
  // An asymmetric measure shows which way +x goes: +columns at 0 deg, +rows at 90 deg.
  const auto cdf = [](double y) { return y < 1 ? 0.0 : 1.0; };  // all the time at y = 1 mm
  const cv::Mat r0 = rasterize_line_measure(cdf, -2, 2, 2.0, 0.0);
  EXPECT_EQ(r0.at<double>(0, 6), 1.0);
  const cv::Mat r90 = rasterize_line_measure(cdf, -2, 2, 2.0, 90.0);
  EXPECT_EQ(r90.at<double>(6, 0), 1.0);
  EXPECT_EQ(cv::sum(r90)[0], 1.0);
  // A point measure (a rest for the whole window) keeps its time, unnormalised, in one pixel.
  const cv::Mat point = rasterize_line_measure([](double) { return 0.3; }, 0.5, 0.5, 2.0, 30.0);
  EXPECT_EQ(cv::sum(point)[0], 0.3);
  EXPECT_EQ(cv::countNonZero(point), 1);
}

TEST(Psf, RotatedBoxIsTheClippedLine) {
  // For the box (linear) profile, each pixel holds the length of the line in its square.
  const auto p = make("linear");
  for (double angle : {10.0, 30.0, 45.0, 63.0, 135.0, 200.0, 333.0}) {
    const double ppm = 3.3;
    const Psf psf = psf_from_profile(*p, ppm, angle);
    ASSERT_EQ(psf.kernel.rows % 2, 1);
    ASSERT_EQ(psf.kernel.cols % 2, 1);
    EXPECT_NO_THROW(validate_psf(psf.kernel));
    const int hy = psf.kernel.rows / 2, hx = psf.kernel.cols / 2;
    const double r = 3 * ppm, c = std::cos(angle * M_PI / 180), s = std::sin(angle * M_PI / 180);
    for (int i = 0; i < psf.kernel.rows; ++i)
      for (int j = 0; j < psf.kernel.cols; ++j) {
        const double len = clipped_length(-r * c, -r * s, r * c, r * s, j - hx - 0.5, j - hx + 0.5,
                                          i - hy - 0.5, i - hy + 0.5);
        EXPECT_NEAR(psf.kernel.at<float>(i, j), len / (2 * r), 1e-6) << angle << " " << i << " " << j;
      }
  }
}

TEST(Psf, RotatedKernelsSumToOneAndAreSymmetric) {
  for (const auto& name : kNames)
    for (double angle : {17.0, 45.0, 120.0}) {
      const Psf psf = psf_from_profile(*make(name), 6.0, angle);
      EXPECT_NEAR(cv::sum(psf.kernel)[0], 1, 1e-6) << name;
      cv::Mat rotated;
      cv::flip(psf.kernel, rotated, -1);  // the profiles' RTDs are symmetric
      EXPECT_LT(l1(psf.kernel, rotated), 1e-6) << name << " " << angle;
    }
}

TEST(Psf, ExactAgainstSampled) {
  const double t_c = 1.7, x_eps = 60;
  for (const auto& name : kNames) {
    const auto p = make(name);
    for (double angle : {0.0, 25.0}) {
      SCOPED_TRACE(name + " " + std::to_string(angle));
      // Dense samples of the window plus constant-speed margins that t_begin/t_end cut off.
      std::vector<double> t, x;
      const int n = 20000;
      const double h = p->tau() / 2, v = p->entry_speed();
      t.push_back(t_c - h - 0.1), x.push_back(x_eps - p->gamma() - 0.1 * v);
      for (int k = 0; k <= n; ++k) {
        const double s = -h + p->tau() * k / n;
        t.push_back(t_c + s);
        x.push_back(x_eps + p->position(s));
      }
      t.push_back(t_c + h + 0.1), x.push_back(x_eps + p->gamma() + 0.1 * v);
      const Psf exact = psf_from_profile(*p, 8.0, angle);
      const Psf sampled = psf_from_samples(t, x, t_c - h, t_c + h, x_eps, 8.0, angle);
      ASSERT_EQ(sampled.kernel.size(), exact.kernel.size());
      EXPECT_LT(l1(sampled.kernel, exact.kernel), 1e-3);
      EXPECT_EQ(sampled.source, PsfSource::Measured);
    }
  }
}

TEST(Psf, SampledKernelOfARestIsOnePixel) {
  const Psf psf = psf_from_samples({0, 1}, {5.02, 5.02}, 0, 1, 5.0, 10.0);
  ASSERT_EQ(psf.kernel.cols, 1);
  EXPECT_EQ(psf.kernel.at<float>(0, 0), 1.0f);
  // Interpolated ends: 0.5 s from 0.5 to 1 mm at 1 mm/s, then 0.5 s at rest at 1 mm.
  const Psf half = psf_from_samples({0, 1, 3}, {0, 1, 1}, 0.5, 1.5, 0.0, 2.0);
  ASSERT_EQ(half.kernel.cols, 5);  // reach 1 mm = 2 px
  EXPECT_NEAR(half.kernel.at<float>(0, 4), 0.75, 1e-7);  // [0.75, 1.25] mm: 0.25 mm + the rest
  EXPECT_NEAR(half.kernel.at<float>(0, 3), 0.25, 1e-7);  // [0.25, 0.75] mm: 0.5 .. 0.75 mm
  EXPECT_NEAR(cv::sum(half.kernel)[0], 1, 1e-7);
}

TEST(Psf, ValidateAndErrors) {
  auto param = [](auto f) {
    try {
      f();
    } catch (const InvalidArgument& e) {
      return e.parameter();
    }
    return std::string("no throw");
  };
  cv::Mat k = (cv::Mat_<float>(1, 3) << 0.25f, 0.5f, 0.25f);
  EXPECT_NO_THROW(validate_psf(k));
  EXPECT_EQ(param([&] { validate_psf(cv::Mat()); }), "psf kernel size");
  EXPECT_EQ(param([&] { validate_psf(cv::Mat(1, 3, CV_8U, cv::Scalar(1))); }), "psf kernel type");
  EXPECT_EQ(param([&] { validate_psf(cv::Mat(1, 3, CV_32FC2, cv::Scalar(0.1, 0.1))); }), "psf kernel type");
  cv::Mat bad = k.clone();
  bad.at<float>(0, 1) = -0.5f;
  EXPECT_EQ(param([&] { validate_psf(bad); }), "psf kernel(0, 1)");
  bad.at<float>(0, 1) = NAN;
  EXPECT_EQ(param([&] { validate_psf(bad); }), "psf kernel(0, 1)");
  bad.at<float>(0, 1) = 0.6f;
  EXPECT_EQ(param([&] { validate_psf(bad); }), "psf kernel sum");
  EXPECT_NO_THROW(validate_psf(bad, 0.2));
  EXPECT_EQ(param([&] { validate_psf(k, 0); }), "psf tolerance");

  const auto p = make("erfinv");
  EXPECT_EQ(param([&] { psf_from_profile(*p, 0); }), "px_per_mm");
  EXPECT_EQ(param([&] { psf_from_profile(*p, NAN); }), "px_per_mm");
  EXPECT_EQ(param([&] { psf_from_profile(*p, 8, INFINITY); }), "angle_deg");
  const std::vector<double> t{0, 1, 2}, x{0, 1, 2};
  EXPECT_EQ(param([&] { psf_from_samples(t, x, -0.1, 1, 0, 8); }), "t_begin");
  EXPECT_EQ(param([&] { psf_from_samples(t, x, 0, 2.1, 0, 8); }), "t_end");
  EXPECT_EQ(param([&] { psf_from_samples(t, x, 1, 1, 0, 8); }), "t_end");
  EXPECT_EQ(param([&] { psf_from_samples(t, x, NAN, 1, 0, 8); }), "t_begin");
  EXPECT_EQ(param([&] { psf_from_samples(t, x, 0, 1, NAN, 8); }), "x_eps");
  EXPECT_EQ(param([&] { psf_from_samples(t, x, 0, 1, 0, -8); }), "px_per_mm");
  EXPECT_EQ(param([&] { psf_from_samples(t, {0, 1}, 0, 1, 0, 8); }), "number of positions");
  EXPECT_EQ(param([&] { psf_from_samples({0, 2, 1}, x, 0, 1, 0, 8); }), "t[2]");
  EXPECT_EQ(param([&] { rasterize_line_measure([](double) { return 0.0; }, 1, 0, 8, 0); }), "y_hi");
}

TEST(Psf, SourceNames) {
  EXPECT_EQ(to_string(PsfSource::Expected), "expected");
  EXPECT_EQ(to_string(PsfSource::Executed), "executed");
  EXPECT_EQ(to_string(PsfSource::Measured), "measured");
  EXPECT_EQ(to_string(static_cast<PsfSource>(7)), "unknown(7)");
}
