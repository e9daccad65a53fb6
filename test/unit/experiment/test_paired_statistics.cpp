#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/experiment/paired_statistics.hpp"

using namespace erfinv_stage;

// Student's sleep data (Cushny & Peebles 1905), the textbook paired example: extra sleep
// of 10 patients under two drugs. R: t.test(extra ~ group, data = sleep, paired = TRUE)
// gives t = -4.0621, df = 9, p-value = 0.002833, mean difference -1.58.
TEST(PairedTTest, StudentSleepData) {
  const std::vector<double> drug1{0.7, -1.6, -0.2, -1.2, -0.1, 3.4, 3.7, 0.8, 0.0, 2.0};
  const std::vector<double> drug2{1.9, 0.8, 1.1, 0.1, -0.1, 4.4, 5.5, 1.6, 4.6, 3.4};
  const PairedTTest r = paired_t_test(drug1, drug2);
  EXPECT_EQ(r.n, 10u);
  EXPECT_NEAR(r.mean_difference, -1.58, 1e-12);
  EXPECT_NEAR(r.std_difference, 1.2299954832, 1e-9);
  EXPECT_NEAR(r.t, -4.0621, 5e-5);
  EXPECT_DOUBLE_EQ(r.degrees_of_freedom, 9.0);
  EXPECT_NEAR(r.p_two_sided, 0.002833, 5e-7);
  // Swapping the samples flips t, not p.
  const PairedTTest s = paired_t_test(drug2, drug1);
  EXPECT_NEAR(s.t, 4.0621, 5e-5);
  EXPECT_NEAR(s.p_two_sided, r.p_two_sided, 1e-15);
}

// Hand-computed: d = {1, 2, 3}: mean 2, sd 1, t = 2 / (1/sqrt 3) = 3.4641, df 2;
// two-sided p = 1 - 2 / sqrt(2 + t^2) ... for df = 2 the t CDF is closed form:
// P(|T| >= t) = 1 - t / sqrt(2 + t^2) = 1 - 3.4641/3.7417 = 0.07418.
TEST(PairedTTest, HandComputedTwoDegreesOfFreedom) {
  const PairedTTest r = paired_t_test({2, 4, 6}, {1, 2, 3});
  const double t = 2.0 * std::sqrt(3.0);
  EXPECT_NEAR(r.t, t, 1e-12);
  EXPECT_NEAR(r.p_two_sided, 1.0 - t / std::sqrt(2.0 + t * t), 1e-12);
}

TEST(PairedTTest, DegenerateDifferences) {
  const PairedTTest same = paired_t_test({1, 2, 3}, {1, 2, 3});
  EXPECT_TRUE(std::isnan(same.t));
  EXPECT_EQ(same.p_two_sided, 1.0);
  const PairedTTest shift = paired_t_test({2, 3, 4}, {1, 2, 3});
  EXPECT_TRUE(std::isinf(shift.t));
  EXPECT_GT(shift.t, 0);
  EXPECT_EQ(shift.p_two_sided, 0.0);
}

TEST(PairedTTest, RejectsBadSamples) {
  EXPECT_THROW(paired_t_test({1, 2}, {1, 2, 3}), InvalidArgument);
  EXPECT_THROW(paired_t_test({1}, {2}), InvalidArgument);
  EXPECT_THROW(paired_t_test({1, NAN}, {2, 3}), InvalidArgument);
}

TEST(Summarize, MeanAndSampleStd) {
  const SampleSummary s = summarize({2, 4, 4, 4, 5, 5, 7, 9});
  EXPECT_EQ(s.n, 8u);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_NEAR(s.std, std::sqrt(32.0 / 7.0), 1e-12);  // n - 1, not the population 2.0
  EXPECT_TRUE(std::isnan(summarize({}).mean));
  EXPECT_TRUE(std::isnan(summarize({1.0}).std));
}
