#include "erfinv_stage/design/recommendation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "erfinv_stage/design/optimal_rtd.hpp"

namespace erfinv_stage {
namespace {

constexpr double kTie = 1e-3;

std::string g4(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

Candidate evaluate(const RecommendationRequest& r, const RestorationErrorPredictor& predictor,
                   const std::string& name, double v_e) {
  Candidate c;
  c.profile = name;
  c.entry_speed = v_e;
  CaptureRequest capture = r.capture;
  capture.profile.name = name;
  capture.profile.entry_speed = v_e;
  capture.profile.delta = 0;
  capture.profile.table_y.clear();
  capture.profile.table_value.clear();
  try {
    CapturePlan plan;
    if (name == "optimal") {
      OptimalRtdRequest o;
      o.capture = capture;
      o.px_per_mm = r.px_per_mm;
      o.t_final_max = r.t_final_max;
      o.model = predictor.model();
      o.free_entry = true;  // it may enter slower than v_e: never worse than linear, say
      OptimalRtd designed = design_optimal_rtd(o);
      c.spec = designed.spec;
      plan = designed.plan;
    } else {
      c.spec = capture.profile;
      plan = plan_capture(capture);
      if (r.t_final_max > 0 && plan.t_final > r.t_final_max)
        throw InvalidArgument("t_final", plan.t_final,
                              "exceeds t_final_max = " + number(r.t_final_max) + " s",
                              r.t_final_max);
    }
    c.feasible = true;
    c.window = plan.profile;
    c.window_entry_speed = plan.profile->entry_speed();
    if (!follows_entry_speed(name)) c.entry_speed = c.window_entry_speed;
    c.t_final = plan.t_final;
    c.peak_accel = plan.peak_accel;
    c.peak_accel_window = plan.peak_accel_window;
    c.control_effort = plan.control_effort;
    c.min_speed = plan.profile->min_speed();
    c.predicted = predictor.predict(psf_from_profile(*plan.profile, r.px_per_mm).kernel);
  } catch (const InvalidArgument& e) {
    c.feasible = false;
    c.reason = e.what();
    c.binding = binding_limit(e);
    if (std::isfinite(e.nearest_feasible())) c.nearest = e.parameter() + " " + g4(e.nearest_feasible());
  }
  return c;
}

}  // namespace

std::vector<std::string> default_candidates() {
  return {"linear", "parabolic", "parabolic_rtd", "erfinv", "dwell", "optimal"};
}

bool follows_entry_speed(const std::string& p) {
  return p != "linear" && p != "parabolic" && p != "uniform";
}

std::string binding_limit(const InvalidArgument& e) {
  std::string text = e.parameter() + " " + e.bound();
  for (std::size_t at; (at = text.find("no a_max")) != std::string::npos;) text.erase(at, 8);
  for (const char* limit : {"t_final_max", "v_min", "v_max", "a_max", "j_max", "travel"})
    if (text.find(limit) != std::string::npos) return limit;
  if (e.parameter() == "x0" || e.parameter() == "xf") return "travel";
  return "profile";
}

std::string candidate_label(const Candidate& c) {
  if (!follows_entry_speed(c.profile)) return c.profile;
  std::string s = c.profile + " at " + g4(c.entry_speed) + " mm/s";
  if (c.feasible && std::fabs(c.window_entry_speed - c.entry_speed) > 1e-3 * c.entry_speed)
    s += " (entered at " + g4(c.window_entry_speed) + ")";
  return s;
}

Recommendation recommend(const RecommendationRequest& r) {
  std::vector<double> speeds = r.entry_speeds;
  if (speeds.empty()) speeds.push_back(r.capture.profile.entry_speed);
  for (double v : speeds) require_positive("entry_speed", v);
  if (r.candidates.empty()) throw InvalidArgument("candidates", 0.0, "the list is empty");
  const std::vector<std::string> known = profile_names();
  for (const auto& n : r.candidates)
    if (n == "table" || std::find(known.begin(), known.end(), n) == known.end())
      throw InvalidArgument("candidate", "'" + n + "'",
                            "must be a profile that needs no samples (linear, parabolic, "
                            "parabolic_rtd, erfinv, gaussian, dwell, uniform, optimal)");
  const RestorationErrorPredictor predictor(r.model);  // validates the model

  Recommendation out;
  for (const auto& name : r.candidates) {
    if (follows_entry_speed(name)) {
      for (double v : speeds) out.candidates.push_back(evaluate(r, predictor, name, v));
    } else {
      out.candidates.push_back(evaluate(r, predictor, name, speeds.front()));
    }
  }
  int feasible = 0;
  for (std::size_t i = 0; i < out.candidates.size(); ++i) {
    const Candidate& c = out.candidates[i];
    if (!c.feasible) continue;
    ++feasible;
    if (out.pick < 0 || c.predicted.mse < out.candidates[out.pick].predicted.mse * (1 - kTie))
      out.pick = static_cast<int>(i);
  }
  if (out.pick < 0) {
    out.reason = "no candidate fits the limits:";
    for (const Candidate& c : out.candidates) out.reason += " " + candidate_label(c) + ": " + c.reason + ";";
    out.reason.pop_back();
    return out;
  }
  const Candidate& best = out.candidates[out.pick];
  const Candidate* next = nullptr;
  for (const Candidate& c : out.candidates)
    if (c.feasible && &c != &best && (!next || c.predicted.mse < next->predicted.mse)) next = &c;
  out.reason = candidate_label(best) + ": predicted MSE " + g4(best.predicted.mse) +
               ", the lowest of " + std::to_string(feasible) + " feasible candidate" +
               (feasible == 1 ? "" : "s") + " (" +
               std::to_string(out.candidates.size() - feasible) + " ruled out by the limits)";
  if (next)
    out.reason += "; next " + candidate_label(*next) + " " + g4(next->predicted.mse) + " (" +
                  (next->predicted.mse >= best.predicted.mse ? "+" : "") +
                  g4(100 * (next->predicted.mse / best.predicted.mse - 1)) + " %)";
  out.reason += "; t_f " + g4(best.t_final) + " s, peak acceleration " + g4(best.peak_accel) +
                " mm/s^2";
  return out;
}

}  // namespace erfinv_stage
