// Residence-time analysis of sampled motion: exact splitting, rests, revisits, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/residence_time.hpp"

using namespace erfinv_stage;

TEST(ResidenceTime, ConstantSpeedFillsBinsEvenly) {
  const auto r = residence_time({0, 1}, {0, 10}, 1.0);
  ASSERT_EQ(r.time.size(), 10u);
  EXPECT_EQ(r.x_min, 0);
  for (double v : r.time) EXPECT_NEAR(v, 0.1, 1e-15);
  EXPECT_NEAR(r.total(), 1, 1e-15);
  EXPECT_NEAR(r.density(3), 0.1, 1e-15);
}

TEST(ResidenceTime, RestIsADiracInItsBin) {
  // 0 -> 0.5 mm in 1 s, rest 2 s, 0.5 -> 1 mm in 1 s; bins of 0.25 mm.
  const auto r = residence_time({0, 1, 3, 4}, {0, 0.5, 0.5, 1}, 0.25);
  ASSERT_EQ(r.time.size(), 4u);
  EXPECT_NEAR(r.time[0], 0.5, 1e-15);
  EXPECT_NEAR(r.time[1], 0.5, 1e-15);
  EXPECT_NEAR(r.time[2], 2.5, 1e-15);  // the rest at 0.5 lies in [0.5, 0.75)
  EXPECT_NEAR(r.time[3], 0.5, 1e-15);
  EXPECT_NEAR(r.total(), 4, 1e-15);
}

TEST(ResidenceTime, RevisitsAddAndReversalsAreHandled) {
  // 0 -> 2 -> 0.5 -> 2 mm at 1 mm/s; bins of 0.5 mm.
  const auto r = residence_time({0, 2, 3.5, 5}, {0, 2, 0.5, 2}, 0.5);
  ASSERT_EQ(r.time.size(), 4u);
  EXPECT_NEAR(r.time[0], 0.5, 1e-14);
  EXPECT_NEAR(r.time[1], 1.5, 1e-14);
  EXPECT_NEAR(r.time[2], 1.5, 1e-14);
  EXPECT_NEAR(r.time[3], 1.5, 1e-14);
  // A turn inside one bin.
  const auto q = residence_time({0, 1, 2}, {0.1, 0.3, 0.2}, 1.0, 0.0);
  ASSERT_EQ(q.time.size(), 1u);
  EXPECT_NEAR(q.time[0], 2, 1e-15);
}

TEST(ResidenceTime, ExactForPiecewiseLinearSamples) {
  // Random non-monotone samples with rests: the bins equal ResidenceCdf differenced at the bin
  // edges (an independent sweep) and a brute-force sub-sampled count.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<double> t{0}, x{unit(rng)};
    for (int i = 0; i < 30; ++i) {
      t.push_back(t.back() + (unit(rng) < 0.1 ? 0.0 : unit(rng)));
      x.push_back(unit(rng) < 0.15 ? x.back() : 3 * unit(rng) - 1);
    }
    const double w = 0.05 + 0.3 * unit(rng);
    const auto r = residence_time(t, x, w);
    const ResidenceCdf cdf(t, x);
    EXPECT_NEAR(r.total(), t.back(), 1e-12);
    EXPECT_NEAR(cdf.total(), t.back(), 1e-12);
    for (std::size_t b = 1; b + 1 < r.time.size(); ++b) {
      // Bins are [lo, hi); the CDF is time at <= x. They differ only on Diracs at edges, which
      // random positions do not hit.
      const double lo = r.x_min + b * w, hi = lo + w;
      EXPECT_NEAR(r.time[b], cdf(hi) - cdf(lo), 1e-12) << trial << " " << b;
    }
    if (trial < 20) {
      std::vector<double> brute(r.time.size(), 0.0);
      const int sub = 2000;
      for (std::size_t i = 0; i + 1 < t.size(); ++i)
        for (int k = 0; k < sub; ++k) {
          const double f = (k + 0.5) / sub, p = x[i] + f * (x[i + 1] - x[i]);
          const auto bin = std::min<std::size_t>(r.time.size() - 1, std::floor((p - r.x_min) / w));
          brute[bin] += (t[i + 1] - t[i]) / sub;
        }
      for (std::size_t b = 0; b < brute.size(); ++b) EXPECT_NEAR(r.time[b], brute[b], 2e-3);
    }
  }
}

TEST(ResidenceTime, GivenOrigin) {
  const auto r = residence_time({0, 1}, {1, 2}, 0.5, -0.25);
  ASSERT_EQ(r.time.size(), 5u);  // [-0.25, 2.25)
  EXPECT_NEAR(r.time[0], 0, 1e-15);
  EXPECT_NEAR(r.time[2], 0.25, 1e-15);
  EXPECT_NEAR(r.time[4], 0.25, 1e-15);
  // A point on the last edge belongs to the last bin; one sample spot is one bin.
  EXPECT_EQ(residence_time({0, 1}, {0, 1}, 0.5).time.size(), 2u);
  const auto still = residence_time({0, 2}, {4, 4}, 0.1);
  ASSERT_EQ(still.time.size(), 1u);
  EXPECT_EQ(still.time[0], 2);
}

TEST(ResidenceTime, CdfIsRightContinuousAtRests) {
  const ResidenceCdf cdf({0, 1, 3, 4}, {0, 0.5, 0.5, 1});
  EXPECT_NEAR(cdf(std::nextafter(0.5, 0.0)), 1, 1e-12);
  EXPECT_NEAR(cdf(0.5), 3, 1e-15);
  EXPECT_NEAR(cdf(0.75), 3.5, 1e-15);
  EXPECT_EQ(cdf(-1), 0);
  EXPECT_EQ(cdf(5), 4);
  EXPECT_EQ(cdf.x_min(), 0);
  EXPECT_EQ(cdf.x_max(), 1);
}

TEST(ResidenceTime, CdfKeepsDigitsWithTinyMoves) {
  // A 1e-12 mm creep (density 1e12 s/mm) must not leave a residue on the rest of the range.
  const ResidenceCdf cdf({0, 1, 2, 3}, {0, 1, 1 + 1e-12, 2});
  EXPECT_NEAR(cdf(1.5), 2.5, 1e-12);
  EXPECT_NEAR(cdf(2), 3, 1e-12);
}

TEST(ResidenceTime, BadInput) {
  auto param = [](auto f) {
    try {
      f();
    } catch (const InvalidArgument& e) {
      return e.parameter();
    }
    return std::string("no throw");
  };
  EXPECT_EQ(param([] { residence_time({0, 1}, {0}, 1); }), "number of positions");
  EXPECT_EQ(param([] { residence_time({0}, {0}, 1); }), "number of samples");
  EXPECT_EQ(param([] { residence_time({0, NAN}, {0, 1}, 1); }), "t[1]");
  EXPECT_EQ(param([] { residence_time({0, 1}, {0, INFINITY}, 1); }), "x[1]");
  EXPECT_EQ(param([] { residence_time({0, 1, 0.5}, {0, 1, 2}, 1); }), "t[2]");
  EXPECT_EQ(param([] { residence_time({0, 1}, {0, 1}, 0); }), "bin_width");
  EXPECT_EQ(param([] { residence_time({0, 1}, {0, 1}, -1); }), "bin_width");
  EXPECT_EQ(param([] { residence_time({0, 1}, {0, 1}, NAN); }), "bin_width");
  EXPECT_EQ(param([] { residence_time({0, 1}, {0, 1e3}, 1e-9); }), "bin_width");
  EXPECT_EQ(param([] { residence_time({0, 1}, {0, 1}, 0.1, 0.5); }), "x_min");
  EXPECT_EQ(param([] { residence_time({0, 1}, {0, 1}, 0.1, INFINITY); }), "x_min");
  EXPECT_EQ(param([] { ResidenceCdf({0, 1, 0}, {0, 1, 2}); }), "t[2]");
}
