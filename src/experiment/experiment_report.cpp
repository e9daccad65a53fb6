#include "erfinv_stage/experiment/experiment_report.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <stdexcept>

#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/core/exposure_profile.hpp"
#include "erfinv_stage/core/profile_factory.hpp"

namespace erfinv_stage {
namespace {

std::string g10(double v) {
  if (std::isnan(v)) return "";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string csv_quoted(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return q + "\"";
}

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

std::ofstream open_out(const std::string& path) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write '" + path + "'");
  return f;
}

void close_out(std::ofstream& f, const std::string& path) {
  f.close();
  if (!f) throw std::runtime_error("writing '" + path + "' failed");
}

const char* table_caption(const std::string& table) {
  if (table == "II") return "Average MSE of reconstructed images for various entry velocities";
  if (table == "III") return "Average MSE of reconstructed images for various traveled distances";
  return "Average MSE of reconstructed images for various noise levels";
}

std::string row_label(const Configuration& c) {
  if (c.table == "II") return g10(c.entry_speed) + " mm/s";
  if (c.table == "III") return g10(c.gamma) + " mm";
  return g10(c.sigma);
}

std::string fixed_text(const Configuration& c) {
  std::ostringstream os;
  if (c.table == "II") os << "gamma = " << g10(c.gamma) << " mm and sigma = " << g10(c.sigma);
  if (c.table == "III") os << "v_e = " << g10(c.entry_speed) << " mm/s and sigma = " << g10(c.sigma);
  if (c.table == "IV") os << "gamma = " << g10(c.gamma) << " mm and v_e = " << g10(c.entry_speed) << " mm/s";
  return os.str();
}

std::string boundary_text(const std::string& b) {
  if (b == "zero") return "zero padding (as scikit-image's richardson_lucy)";
  if (b == "symmetric") return "symmetric (mirror, consistent with the forward blur)";
  return b;
}

const ProfileOutcome* find_profile(const ConfigurationResult& r, const std::string& name) {
  for (const auto& p : r.profiles)
    if (p.profile == name) return &p;
  return nullptr;
}

const PairComparison* find_test(const ConfigurationResult& r, const std::string& a,
                                const std::string& b) {
  for (const auto& t : r.tests)
    if ((t.a == a && t.b == b) || (t.a == b && t.b == a)) return &t;
  return nullptr;
}

std::string pad(const std::string& s, std::size_t w) {
  return s.size() >= w ? s + " " : s + std::string(w - s.size(), ' ');
}

}  // namespace

std::string profile_title(const std::string& profile) {
  static const std::map<std::string, std::string> titles{
      {"linear", "Linear"}, {"parabolic", "Parabolic"}, {"erfinv", "Inverse Error"},
      {"dwell", "Dwell"}, {"uniform", "Uniform RTD"}, {"gaussian", "Gaussian RTD"},
      {"parabolic_rtd", "Parabolic RTD"}, {"optimal", "Optimal RTD"}, {"recommend", "Recommended"}};
  const auto it = titles.find(profile);
  return it == titles.end() ? profile : it->second;
}

std::string paper_number(double v) {
  if (std::isnan(v)) return "n/a";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (v == 0) return "0";
  int e = static_cast<int>(std::floor(std::log10(std::fabs(v))));
  double m = v / std::pow(10.0, e);
  if (std::fabs(std::round(m * 1000) / 1000) >= 10) {  // 9.9996 rounds up to 10.000
    m /= 10;
    ++e;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3fE%d", m, e);
  return buf;
}

void print_tables(std::ostream& os, const ExperimentResult& result) {
  const ExperimentConfig& cfg = result.config;
  const std::size_t n = result.image_names.size();
  for (const auto& table : table_names()) {
    for (const auto& boundary : cfg.boundaries) {
      for (const std::string region : {"full", "interior"}) {
        std::vector<const ConfigurationResult*> rows;
        for (const auto& r : result.rows)
          if (r.configuration.table == table && r.boundary == boundary && r.region == region)
            rows.push_back(&r);
        if (rows.empty()) continue;
        const bool diff = table == "IV" && find_profile(*rows[0], "parabolic") &&
                          find_profile(*rows[0], "erfinv");
        os << "TABLE " << table << ". " << table_caption(table) << " with "
           << fixed_text(rows[0]->configuration) << ".\n";
        os << "  RL boundary: " << boundary_text(boundary)
           << "; forward blur: symmetric; region: ";
        if (region == "full")
          os << "full frame";
        else
          os << "interior (kernel half-length dropped at the left and right edges)";
        os << ".\n  Mean (std) of MSE over " << n << " images; " << cfg.iterations
           << " RL iterations; " << g10(cfg.px_per_mm) << " px/mm; tau = " << g10(cfg.tau)
           << " s; lambda = " << g10(cfg.lambda)
           << (cfg.lambda == 0 ? " (no shot noise)" : "") << "; seed " << cfg.seed << ".\n";
        const std::size_t w0 = 12, w = 22;
        os << pad(table == "II" ? "v_e" : table == "III" ? "gamma" : "sigma", w0);
        if (region == "interior") os << pad("border", 8);
        for (const auto& p : rows[0]->profiles) os << pad(profile_title(p.profile), w);
        if (diff) os << pad("Difference", 12) << "p (paired t)";
        os << "\n";
        std::vector<std::string> notes;
        for (const ConfigurationResult* r : rows) {
          os << pad(row_label(r->configuration), w0);
          if (region == "interior") os << pad(std::to_string(r->border_px) + " px", 8);
          for (const auto& p : r->profiles) {
            if (!p.feasible) {
              notes.push_back(profile_title(p.profile) + " at " + row_label(r->configuration) +
                              ": " + p.reason);
              os << pad("infeasible [" + std::to_string(notes.size()) + "]", w);
              continue;
            }
            const SampleSummary s = summarize(p.mse);
            if (!p.reason.empty()) {  // recommend: its pick
              notes.push_back(profile_title(p.profile) + " at " + row_label(r->configuration) +
                              ": " + p.reason);
              os << pad(paper_number(s.mean) + " [" + std::to_string(notes.size()) + "]", w);
              continue;
            }
            os << pad(paper_number(s.mean) + " (" + paper_number(s.std) + ")", w);
          }
          if (diff) {
            const ProfileOutcome* a = find_profile(*r, "parabolic");
            const ProfileOutcome* b = find_profile(*r, "erfinv");
            const PairComparison* t = find_test(*r, "parabolic", "erfinv");
            if (a->feasible && b->feasible)
              os << pad(paper_number(summarize(a->mse).mean - summarize(b->mse).mean), 12)
                 << (t ? paper_number(t->mse.p_two_sided) : std::string("n/a"));
            else
              os << pad("n/a", 12) << "n/a";
          }
          os << "\n";
        }
        for (std::size_t k = 0; k < notes.size(); ++k)
          os << "  [" << k + 1 << "] " << notes[k] << "\n";
        os << "\n";
      }
    }
  }
  os << "PREDICTED RESTORATION ERROR against the measured mean MSE (" << to_string(cfg.predictor)
     << " model, scene spectrum " << describe(result.scene)
     << "): Spearman rank correlation over every feasible row (recommend left out).\n";
  for (const auto& a : result.agreement)
    os << "  RL boundary " << pad(a.boundary, 10) << " region " << pad(a.region, 9) << " n "
       << pad(std::to_string(a.n), 5) << " rho "
       << (std::isnan(a.spearman) ? std::string("n/a") : g10(std::round(a.spearman * 1e4) / 1e4))
       << "\n";
}

void write_csv(const std::string& path, const ExperimentResult& result) {
  std::ofstream f = open_out(path);
  f << "table,boundary,region,gamma_mm,entry_speed_mm_s,sigma,profile,n,mse_mean,mse_std,"
       "psnr_mean,psnr_std,ssim_mean,ssim_std,observed_mse_mean,observed_mse_std,border_px,"
       "kernel_taps,delta_mm,status,reason,predicted_mse\n";
  for (const auto& r : result.rows) {
    for (const auto& p : r.profiles) {
      const SampleSummary mse = summarize(p.mse), psnr = summarize(p.psnr),
                          ssim = summarize(p.ssim), obs = summarize(p.observed_mse);
      const Configuration& c = r.configuration;
      f << c.table << ',' << r.boundary << ',' << r.region << ',' << g10(c.gamma) << ','
        << g10(c.entry_speed) << ',' << g10(c.sigma) << ',' << p.profile << ',' << mse.n << ','
        << g10(mse.mean) << ',' << g10(mse.std) << ',' << g10(psnr.mean) << ','
        << g10(psnr.std) << ',' << g10(ssim.mean) << ',' << g10(ssim.std) << ','
        << g10(obs.mean) << ',' << g10(obs.std) << ',' << r.border_px << ','
        << p.kernel_taps << ',' << g10(p.delta) << ',' << (p.feasible ? "ok" : "infeasible")
        << ',' << csv_quoted(p.reason) << ',' << g10(p.predicted_mse) << '\n';
    }
  }
  close_out(f, path);
}

void write_json(const std::string& path, const ExperimentResult& result) {
  using nlohmann::json;
  const ExperimentConfig& c = result.config;
  json j;
  j["config"] = {{"px_per_mm", c.px_per_mm}, {"tau_s", c.tau},
                 {"entry_speeds_mm_s", c.entry_speeds}, {"gammas_mm", c.gammas},
                 {"sigmas", c.sigmas}, {"fixed_gamma_mm", c.fixed_gamma},
                 {"fixed_entry_speed_mm_s", c.fixed_entry_speed},
                 {"fixed_sigma", c.fixed_sigma}, {"lambda", c.lambda},
                 {"profiles", c.profiles}, {"iterations", c.iterations},
                 {"boundaries", c.boundaries}, {"seed", c.seed}, {"tables", c.tables},
                 {"a_max_mm_s2", c.limits.a_max}, {"v_max_mm_s", c.limits.v_max},
                 {"v_min_mm_s", c.limits.v_min},
                 {"forward_boundary", "symmetric"}, {"noise", "eq. 5 alpha sampling, common random numbers per image"},
                 {"ssim", "Wang et al. 2004, 11x11 Gaussian window sigma 1.5, valid region"}};
  j["images"] = result.image_names;
  json rows = json::array();
  for (const auto& r : result.rows) {
    json row = {{"table", r.configuration.table}, {"boundary", r.boundary},
                {"region", r.region}, {"border_px", r.border_px},
                {"gamma_mm", r.configuration.gamma},
                {"entry_speed_mm_s", r.configuration.entry_speed},
                {"sigma", r.configuration.sigma}};
    json profiles = json::array();
    for (const auto& p : r.profiles) {
      auto stats = [](const std::vector<double>& v) {
        const SampleSummary s = summarize(v);
        return std::make_pair(num(s.mean), num(s.std));
      };
      json per_image = {{"mse", json::array()}, {"psnr", json::array()},
                        {"ssim", json::array()}, {"observed_mse", json::array()}};
      for (std::size_t i = 0; i < p.mse.size(); ++i) {
        per_image["mse"].push_back(num(p.mse[i]));
        per_image["psnr"].push_back(num(p.psnr[i]));
        per_image["ssim"].push_back(num(p.ssim[i]));
        per_image["observed_mse"].push_back(num(p.observed_mse[i]));
      }
      const auto mse = stats(p.mse), psnr = stats(p.psnr), ssim = stats(p.ssim),
                 obs = stats(p.observed_mse);
      profiles.push_back({{"profile", p.profile},
                          {"status", p.feasible ? "ok" : "infeasible"},
                          {"reason", p.reason},
                          {"n", p.mse.size()},
                          {"mse_mean", mse.first}, {"mse_std", mse.second},
                          {"psnr_mean", psnr.first}, {"psnr_std", psnr.second},
                          {"ssim_mean", ssim.first}, {"ssim_std", ssim.second},
                          {"observed_mse_mean", obs.first}, {"observed_mse_std", obs.second},
                          {"kernel_taps", p.kernel_taps}, {"delta_mm", num(p.delta)},
                          {"control_effort", num(p.control_effort)},
                          {"predicted_mse", num(p.predicted_mse)},
                          {"per_image", per_image}});
    }
    row["profiles"] = profiles;
    json tests = json::array();
    for (const auto& t : r.tests)
      tests.push_back({{"a", t.a}, {"b", t.b}, {"metric", "mse"}, {"n", t.mse.n},
                       {"mean_difference", num(t.mse.mean_difference)},
                       {"std_difference", num(t.mse.std_difference)}, {"t", num(t.mse.t)},
                       {"df", t.mse.degrees_of_freedom},
                       {"p_two_sided", num(t.mse.p_two_sided)}});
    row["t_tests"] = tests;
    rows.push_back(row);
  }
  j["results"] = rows;
  j["restorations"] = result.restorations;
  j["spectrum"] = {{"exponent", result.scene.exponent},
                   {"amplitude", result.scene.amplitude},
                   {"mean", result.scene.mean},
                   {"mean_square", result.scene.mean_square},
                   {"images", result.scene.images}};
  json agreement = json::array();
  for (const auto& a : result.agreement)
    agreement.push_back({{"boundary", a.boundary}, {"region", a.region}, {"n", a.n},
                         {"spearman", num(a.spearman)}});
  j["predictor"] = {{"model", to_string(c.predictor)}, {"agreement", agreement}};
  std::ofstream f = open_out(path);
  f << j.dump(1) << '\n';
  close_out(f, path);
}

void write_profile_curves(const std::string& path, const ExperimentConfig& config) {
  std::ofstream f = open_out(path);
  f << "curve,profile,entry_speed_mm_s,gamma_mm,delta_mm,x,y\n";
  const double gamma = config.fixed_gamma, tau = config.tau;
  auto line = [&](const char* curve, const std::string& profile, double ve, double delta,
                  double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;  // e.g. the parabolic RTD spike
    f << curve << ',' << profile << ',' << g10(ve) << ',' << g10(gamma) << ',' << g10(delta)
      << ',' << g10(x) << ',' << g10(y) << '\n';
  };
  const int samples = 401;
  for (const auto& name : config.profiles) {
    for (double ve : config.entry_speeds) {
      ProfileSpec spec;
      spec.name = name;
      spec.tau = tau;
      spec.gamma = gamma;
      spec.entry_speed = ve;
      std::unique_ptr<ExposureProfile> p;
      try {
        p = make_profile(spec);
      } catch (const std::exception&) {
        continue;  // infeasible at this speed: reported by the tables
      }
      const double d = p->delta();
      for (int k = 0; k < samples; ++k) {
        const double y = -gamma + 2 * gamma * k / (samples - 1);
        line("rtd", name, ve, d, y, p->residence_density(y));
        const double s = -tau / 2 + tau * k / (samples - 1);
        line("speed", name, ve, d, s, p->velocity(s));
      }
      try {
        CaptureRequest req;  // Table I, the paper's constant v_e outside the window
        req.profile = spec;
        req.paper_timing = true;
        const CapturePlan plan = plan_capture(req);
        const double dt = (plan.move.t_end() - plan.move.t_begin()) / 800;
        for (const TrajectoryState& st : plan.move.sample(dt))
          line("trajectory", name, ve, d, st.t, st.x);
      } catch (const std::exception&) {
        // A profile the planner cannot time the paper's way has no Fig. 5 curve.
      }
    }
  }
  // Fig. 7: delta against E over entry speeds from just above 2 gamma / tau.
  const double v_min = 2 * gamma / tau;
  for (int k = 1; k <= 80; ++k) {
    const double ve = v_min * std::pow(20.0, k / 80.0) * (1 + 1e-3);
    ProfileSpec spec;
    spec.name = "erfinv";
    spec.tau = tau;
    spec.gamma = gamma;
    spec.entry_speed = ve;
    try {
      const auto p = make_profile(spec);
      line("effort", "erfinv", ve, p->delta(), p->delta(), p->control_effort());
    } catch (const std::exception&) {
    }
  }
  close_out(f, path);
}

}  // namespace erfinv_stage
