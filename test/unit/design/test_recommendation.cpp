// The recommendation: one row per candidate and entry speed, infeasible rows with their binding
// limit, the pick is the lowest predicted error (near ties to the closed form), and designed
// capture requests ("optimal", "recommend") become plannable ones that say what they chose.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/design/designed_capture.hpp"
#include "erfinv_stage/design/recommendation.hpp"

using namespace erfinv_stage;

namespace {

RecommendationRequest request(std::vector<double> speeds, double a_max = 0, double v_min = 0) {
  RecommendationRequest r;
  r.capture.profile.tau = 0.5;
  r.capture.profile.gamma = 3;
  r.entry_speeds = std::move(speeds);
  r.capture.limits.a_max = a_max;
  r.capture.limits.v_min = v_min;
  return r;
}

const Candidate* find(const Recommendation& r, const std::string& profile, double v_e) {
  for (const auto& c : r.candidates)
    if (c.profile == profile && (!follows_entry_speed(profile) || c.entry_speed == v_e)) return &c;
  return nullptr;
}

}  // namespace

TEST(Recommendation, OneRowPerCandidateAndSpeedThePickIsTheLowest) {
  const Recommendation r = recommend(request({20, 50}, 300));
  // linear, parabolic once; parabolic_rtd, erfinv, dwell, optimal at both speeds.
  ASSERT_EQ(r.candidates.size(), 2u + 4 * 2);
  EXPECT_EQ(r.candidates[0].profile, "linear");
  EXPECT_DOUBLE_EQ(r.candidates[0].entry_speed, 12);  // its own: 2 gamma / tau
  ASSERT_GE(r.pick, 0);
  for (const auto& c : r.candidates)
    if (c.feasible) {
      EXPECT_GE(c.predicted.mse, r.candidates[r.pick].predicted.mse * (1 - 1e-3));
    }
  // a_max 300 rules out erfinv, dwell and optimal at 50 mm/s, naming a_max and the nearest
  // feasible entry speed; dwell at 20 mm/s is outside its own range (v_e >= 4 gamma / tau).
  for (const char* name : {"erfinv", "dwell", "optimal", "parabolic_rtd"}) {
    const Candidate* c = find(r, name, 50);
    ASSERT_TRUE(c) << name;
    EXPECT_FALSE(c->feasible) << name;
    EXPECT_EQ(c->binding, "a_max") << name << ": " << c->reason;
    EXPECT_NE(c->nearest.find("entry_speed"), std::string::npos) << c->reason;
  }
  EXPECT_EQ(find(r, "dwell", 20)->binding, "profile");
  // The optimal profile at 20 mm/s stops and rests: far below every fixed profile there.
  const Candidate* opt = find(r, "optimal", 20);
  ASSERT_TRUE(opt->feasible);
  EXPECT_EQ(r.candidates[r.pick].profile, "optimal");
  EXPECT_LT(opt->predicted.mse, 0.1 * find(r, "erfinv", 20)->predicted.mse);
  EXPECT_LT(opt->predicted.mse, 0.1 * find(r, "linear", 0)->predicted.mse);
  EXPECT_LE(opt->peak_accel, 300 * (1 + 1e-9));
  EXPECT_NE(r.reason.find(candidate_label(r.candidates[r.pick])), std::string::npos) << r.reason;
}

TEST(Recommendation, NearTiesGoToTheClosedForm) {
  // Unconstrained at 50 mm/s the optimal window is dwell's: dwell is the pick.
  const Recommendation r = recommend(request({50}));
  ASSERT_GE(r.pick, 0);
  EXPECT_EQ(r.candidates[r.pick].profile, "dwell") << r.reason;
  EXPECT_NEAR(find(r, "optimal", 50)->predicted.mse / find(r, "dwell", 50)->predicted.mse, 1, 0.01);
}

TEST(Recommendation, KeepsMovingUnderVMin) {
  RecommendationRequest q = request({25}, 1000, 20);
  q.capture.profile.gamma = 6;  // 2 gamma / tau = 24 mm/s: windows at >= 20 mm/s exist
  const Recommendation r = recommend(q);
  ASSERT_GE(r.pick, 0);
  for (const auto& c : r.candidates)
    if (c.feasible) {
      EXPECT_GE(c.min_speed, 20 * (1 - 1e-9)) << c.profile;
    }
  EXPECT_EQ(find(r, "dwell", 25)->feasible, false);
  EXPECT_EQ(find(r, "parabolic", 0)->binding, "v_min");
}

// Under v_min 20 at gamma 6 the windows stay near linear's 24 mm/s; the optimal candidate at
// 25 mm/s may enter slower, so it is never worse than linear (zero padding: a window entered at
// exactly 25 mm/s was 0.07 % worse) and with symmetric RL it is better.
TEST(Recommendation, OptimalIsNeverWorseThanLinearUnderVMin) {
  // scripts/test --sanitize (ASan + UBSan at -O1): symmetric only. Zero padding runs RL at every
  // evaluation: 150 CPU seconds there. test_optimal_rtd keeps zero-padded designs there.
#if defined(__SANITIZE_ADDRESS__)
  for (RlBoundary b : {RlBoundary::Symmetric}) {
#else
  for (RlBoundary b : {RlBoundary::Zero, RlBoundary::Symmetric}) {
#endif
    SCOPED_TRACE(b == RlBoundary::Zero ? "zero" : "symmetric");
    RecommendationRequest q = request({25}, 0, 20);
    q.capture.profile.gamma = 6;
    q.model.boundary = b;
    q.model.scene.exponent = 2.71, q.model.scene.amplitude = 1.34e-4;
    const Recommendation r = recommend(q);
    const Candidate* opt = find(r, "optimal", 25);
    const Candidate* lin = find(r, "linear", 0);
    ASSERT_TRUE(opt && opt->feasible) << (opt ? opt->reason : "");
    ASSERT_TRUE(lin && lin->feasible);
    EXPECT_LE(opt->predicted.mse, lin->predicted.mse * (1 + 1e-5));
    EXPECT_GE(opt->window_entry_speed, 20);
    EXPECT_LE(opt->window_entry_speed, 48 * (1 + 1e-12));  // max(v_e, 4 gamma / tau)
    EXPECT_GE(opt->min_speed, 20 * (1 - 1e-9));
    if (b == RlBoundary::Symmetric) {
      EXPECT_LT(opt->predicted.mse, 0.95 * lin->predicted.mse);
    }
    ASSERT_GE(r.pick, 0);
    EXPECT_LE(r.candidates[r.pick].predicted.mse, lin->predicted.mse);
  }
}

TEST(Recommendation, NothingFeasibleAndBadRequests) {
  RecommendationRequest q = request({50}, 0, 30);  // v_min 30 > 2 gamma / tau: nothing fits
  const Recommendation r = recommend(q);
  EXPECT_EQ(r.pick, -1);
  EXPECT_NE(r.reason.find("no candidate fits"), std::string::npos);
  EXPECT_NE(r.reason.find("optimal at 50 mm/s"), std::string::npos) << r.reason;
  q = request({});
  q.capture.profile.entry_speed = 0;
  EXPECT_THROW(recommend(q), InvalidArgument);
  q = request({50});
  q.candidates = {"linear", "spiral"};
  EXPECT_THROW(recommend(q), InvalidArgument);
  q.candidates = {"table"};
  EXPECT_THROW(recommend(q), InvalidArgument);
  q = request({-5});
  EXPECT_THROW(recommend(q), InvalidArgument);
}

TEST(DesignedCapture, OptimalAndRecommendBecomePlannableRequests) {
  DesignSettings s;
  CaptureRequest r;
  r.profile.name = "erfinv";
  r.profile.entry_speed = 50;
  EXPECT_FALSE(is_designed_profile(r.profile));
  DesignedCapture d = design_capture(r, s);
  EXPECT_EQ(d.request.profile.name, "erfinv");
  EXPECT_TRUE(d.summary.empty());

  r.profile.name = "optimal";
  r.profile.entry_speed = 20;
  r.limits.a_max = 300;
  EXPECT_TRUE(is_designed_profile(r.profile));
  d = design_capture(r, s);
  EXPECT_EQ(d.request.profile.name, "optimal");
  EXPECT_FALSE(d.request.profile.table_y.empty());
  EXPECT_FALSE(is_designed_profile(d.request.profile));  // designed: plain samples now
  EXPECT_NE(d.summary.find("active: a_max"), std::string::npos) << d.summary;
  EXPECT_LE(plan_capture(d.request).peak_accel, 300 * (1 + 1e-9));

  r.profile.name = "recommend";
  s.entry_speeds = {20, 25};
  d = design_capture(r, s);
  ASSERT_GE(d.recommendation.pick, 0);
  const Candidate& pick = d.recommendation.candidates[d.recommendation.pick];
  EXPECT_EQ(d.request.profile.name, pick.profile);
  EXPECT_DOUBLE_EQ(d.request.profile.entry_speed, pick.spec.entry_speed);
  EXPECT_EQ(d.summary.rfind("recommend chose " + candidate_label(pick), 0), 0u) << d.summary;
  EXPECT_NO_THROW(plan_capture(d.request));

  r.limits.v_min = 30;  // nothing fits: the error says why
  try {
    design_capture(r, s);
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.parameter(), "profile");
    EXPECT_NE(std::string(e.what()).find("no candidate fits"), std::string::npos);
  }
}

TEST(Recommendation, BindingLimitNames) {
  EXPECT_EQ(binding_limit(InvalidArgument("entry_speed", 50, "exceeds a_max = 3 mm/s^2")), "a_max");
  EXPECT_EQ(binding_limit(InvalidArgument("v_min", 20, "no window")), "v_min");
  EXPECT_EQ(binding_limit(InvalidArgument("xf", 130, "must be within [0, 120]")), "travel");
  EXPECT_EQ(binding_limit(InvalidArgument("entry_speed", 5, "must be > 2 gamma / tau")), "profile");
  EXPECT_EQ(binding_limit(InvalidArgument("entry_speed", 5, "with no a_max (default) ...")),
            "profile");
}
