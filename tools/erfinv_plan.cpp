// erfinv_plan: plans one capture (profile, whole stage move, PSF) and reports it, prints the
// paper's Table I comparison of every profile (--table), or recommends the profile with the
// lowest predicted restoration error under the stage's limits (--recommend).
//
//   erfinv_plan --profile erfinv --gamma 3 --entry-speed 50 --paper-timing --json
//   erfinv_plan --recommend --a-max 300 --v-min 0 --sigma 0.002 --scene-dir DIR [--json]
//   erfinv_plan --profile optimal --a-max 300 --entry-speed 20   (designed, then planned)
//
// Limits are off unless given. A bad or infeasible request exits non-zero with one line on
// stderr naming the parameter, its value and the bound.
#include <boost/program_options.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/core/profile_factory.hpp"
#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/image_io.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "erfinv_stage/design/designed_capture.hpp"
#include "erfinv_stage/design/recommendation.hpp"
#include "erfinv_stage/design/scene_statistics.hpp"
#include "erfinv_stage/experiment/experiment_config.hpp"
#include "erfinv_stage/experiment/experiment_images.hpp"
#include "erfinv_stage/timing/servo_samples.hpp"
#include "erfinv_stage/timing/step_schedule.hpp"
#include "erfinv_stage/timing/step_times_csv.hpp"
#include "tool_main.hpp"

namespace po = boost::program_options;
using namespace erfinv_stage;
using tool::json_number;
using tool::json_string;

namespace {

// Everything the command line sets. New features add fields here and options in add_*_options.
struct Options {
  CaptureRequest request;
  double px_per_mm = 8.0;
  double angle_deg = 0.0;
  double dt = 1e-3;
  bool json = false;
  bool table = false;
  std::string trajectory_csv;
  std::string psf_file;
  double steps_per_mm = 0;    // --steps-per-mm (needed by --step-times)
  std::string step_times_csv;  // --step-times
  // --recommend and --profile optimal: the restoration-error model and the sweep.
  bool recommend = false;
  DesignSettings design;
  std::string entry_speeds = "15,20,25,30,40,50,75,100";
  std::string scene, scene_dir, frame, boundary = "symmetric", predictor = "rl";
  ServoSampling servo;         // --servo-period, --servo-lead-periods, --max-interpolation-error-px
  double servo_lead_periods = kStepgenLagPeriods;
  std::string hal_samples_csv;  // --hal-samples
};

// The servo stream of a plan (--servo-period): where the ticks fall and the samples.
struct ServoPlan {
  ServoTimeline timeline;
  double interpolation_error = 0;  // mm, a T^2 / 8 at the plan's peak acceleration
};

void add_capture_options(po::options_description& d, Options& o) {
  ProfileSpec& p = o.request.profile;
  p.entry_speed = 50.0;  // Table I
  d.add_options()
      ("profile", po::value(&p.name)->default_value(p.name),
       "exposure profile: linear, parabolic, erfinv, dwell, uniform, gaussian, parabolic_rtd, "
       "optimal (designed for the limits and the scene: see the recommendation options)")
      ("x0", po::value(&o.request.x0)->default_value(o.request.x0), "start position, mm")
      ("xf", po::value(&o.request.xf)->default_value(o.request.xf), "end position, mm")
      ("x-eps", po::value(&o.request.x_eps)->default_value(o.request.x_eps), "exposure centre, mm")
      ("t0", po::value(&o.request.t0)->default_value(o.request.t0), "start time, s")
      ("tau", po::value(&p.tau)->default_value(p.tau), "exposure duration, s")
      ("gamma", po::value(&p.gamma)->default_value(p.gamma), "window half-length, mm")
      ("entry-speed", po::value(&p.entry_speed)->default_value(p.entry_speed),
       "speed at the window edges v_e, mm/s (optimal: the fastest it may enter at)")
      ("delta", po::value<double>(), "Gaussian RTD width, mm (instead of --entry-speed)")
      ("paper-timing", po::bool_switch(&o.request.paper_timing),
       "the paper's constant v_e outside the window (reproduces Table I's t_f; not executable)");
}

void add_limit_options(po::options_description& d, Options& o) {
  StageLimits& l = o.request.limits;
  d.add_options()
      ("v-max", po::value(&l.v_max)->default_value(0.0), "speed limit, mm/s (0 = none)")
      ("a-max", po::value(&l.a_max)->default_value(0.0), "acceleration limit, mm/s^2 (0 = none)")
      ("j-max", po::value(&l.j_max)->default_value(0.0), "jerk limit, mm/s^3 (0 = none)")
      ("v-min", po::value(&l.v_min)->default_value(0.0),
       "lowest speed allowed during the exposure, mm/s (0 = none; a platform that must keep "
       "moving)")
      ("travel-min", po::value(&l.travel_min), "lowest reachable position, mm (default: none)")
      ("travel-max", po::value(&l.travel_max), "highest reachable position, mm (default: none)");
}

void add_design_options(po::options_description& d, Options& o) {
  RestorationModel& m = o.design.model;
  d.add_options()
      ("recommend", po::bool_switch(&o.recommend),
       "plan every candidate (linear, parabolic, parabolic_rtd, erfinv, dwell, optimal; the "
       "last four over --entry-speeds) within the limits and print one row each with its "
       "predicted restoration error, and the pick")
      ("entry-speeds", po::value(&o.entry_speeds)->default_value(o.entry_speeds),
       "--recommend's sweep of v_e, mm/s")
      ("t-final-max", po::value(&o.design.t_final_max)->default_value(0.0),
       "latest end of the move, s (0 = none)")
      ("sigma", po::value(&m.sigma)->default_value(m.sigma), "read-noise sigma on [0, 1] (eq. 5)")
      ("lambda", po::value(&m.lambda)->default_value(m.lambda),
       "shot-noise intensity, photo-electrons at full scale (eq. 5; 0 = none)")
      ("scene", po::value(&o.scene), "fit the scene's power spectrum to this image")
      ("scene-dir", po::value(&o.scene_dir),
       "fit the scene's power spectrum to the images in this directory (default: a "
       "natural-image prior)")
      ("frame", po::value(&o.frame), "restored image size WxH, px (default: the scene's, else 256x256)")
      ("iterations", po::value(&m.iterations)->default_value(m.iterations), "Richardson-Lucy iterations")
      ("boundary", po::value(&o.boundary)->default_value(o.boundary),
       "Richardson-Lucy boundary the restoration will use: symmetric, zero, periodic, taper")
      ("predictor", po::value(&o.predictor)->default_value(o.predictor),
       "restoration-error model: rl or wiener");
}

void add_output_options(po::options_description& d, Options& o) {
  d.add_options()
      ("steps-per-mm", po::value(&o.steps_per_mm),
       "drive resolution for --step-times: motor steps/rev x microsteps / lead, steps/mm")
      ("step-times", po::value(&o.step_times_csv),
       "write the exact step schedule to FILE.csv: index,t_s,x_mm,dir (t_s from t0, when the "
       "carriage reaches x_mm, its position after the step)")
      ("servo-period", po::value(&o.servo.period),
       "servo period T of a HAL stream, s: checks the interpolation error a T^2/8 and adds the "
       "tick-aligned exposure to --json")
      ("servo-lead-periods", po::value(&o.servo_lead_periods)->default_value(o.servo_lead_periods),
       "positions lead the plan by this many periods (the stepgen's lag; the driver's hal/position_lead_periods)")
      ("max-interpolation-error-px", po::value(&o.servo.max_interpolation_error_px)
           ->default_value(o.servo.max_interpolation_error_px),
       "bound on a T^2/8, px (at --px-per-mm)")
      ("hal-samples", po::value(&o.hal_samples_csv),
       "write the samples the HAL backend streams to FILE.csv: tick,t_s,x_mm,trigger (needs "
       "--servo-period; t_s: the sample's plan time from t0, tick x T - shift)")
      ("px-per-mm", po::value(&o.px_per_mm)->default_value(o.px_per_mm), "magnification, px/mm")
      ("angle-deg", po::value(&o.angle_deg)->default_value(o.angle_deg),
       "motion direction in the image, degrees")
      ("json", po::bool_switch(&o.json), "print one JSON object")
      ("table", po::bool_switch(&o.table),
       "print every profile at v_e = 25, 50, 100 mm/s (the paper's Table I captures)")
      ("trajectory", po::value(&o.trajectory_csv), "write t,x,v,a samples to FILE.csv")
      ("dt", po::value(&o.dt)->default_value(o.dt), "sample interval for --trajectory, s")
      ("psf", po::value(&o.psf_file),
       "write the PSF: CSV (one kernel row per line), or 32-bit float TIFF for .tif/.tiff");
}

void print_json(std::ostream& os, const CapturePlan& plan, const Psf& psf,
                const std::string& designed, const std::optional<ServoPlan>& servo,
                const ServoSampling& sampling) {
  const ExposureProfile& p = *plan.profile;
  std::vector<std::pair<std::string, std::string>> kv = {
      {"profile", json_string(p.name())},
      {"tau_s", json_number(p.tau())},
      {"gamma_mm", json_number(p.gamma())},
      {"entry_speed_mm_s", json_number(p.entry_speed())},
      {"delta_mm", json_number(p.delta())},
      {"amplitude_s_per_mm", json_number(p.amplitude())},
      {"t_final_s", json_number(plan.t_final)},
      {"t_center_s", json_number(plan.t_center)},
      {"exposure_start_s", json_number(plan.exposure_start)},
      {"exposure_end_s", json_number(plan.exposure_end)},
      {"min_exposure_speed_mm_s", json_number(p.min_speed())},
      {"control_effort", json_number(plan.control_effort)},
      {"control_effort_move", json_number(plan.control_effort_move)},
      {"peak_speed_mm_s", json_number(plan.peak_speed)},
      {"peak_accel_mm_s2", json_number(plan.peak_accel)},
      {"peak_speed_window_mm_s", json_number(plan.peak_speed_window)},
      {"peak_accel_window_mm_s2", json_number(plan.peak_accel_window)},
      {"entry_accel_mm_s2", json_number(plan.entry_accel)},
      {"executable", plan.executable ? "true" : "false"},
      {"paper_timing", plan.request.paper_timing ? "true" : "false"},
      {"psf_length", std::to_string(psf.kernel.cols)},
      {"psf_rows", std::to_string(psf.kernel.rows)},
      {"px_per_mm", json_number(psf.px_per_mm)},
      {"angle_deg", json_number(psf.angle_deg)},
      {"segments", std::to_string(plan.move.segments().size())},
  };
  if (!designed.empty()) kv.emplace_back("design", json_string(designed));
  if (servo) {
    const ServoTimeline& tl = servo->timeline;
    const std::vector<std::pair<std::string, std::string>> more = {
        {"servo_period_s", json_number(tl.period)},
        {"servo_shift_s", json_number(tl.shift)},
        {"servo_ticks", std::to_string(tl.ticks)},
        {"servo_exposure_start_s", json_number(tl.exposure_start())},
        {"servo_exposure_end_s", json_number(tl.exposure_end())},
        {"servo_exposure_ticks", std::to_string(tl.trigger_end - tl.trigger_begin)},
        {"interpolation_error_mm", json_number(servo->interpolation_error)},
        {"interpolation_error_px", json_number(servo->interpolation_error * sampling.px_per_mm)},
        {"interpolation_bound_mm", json_number(sampling.max_interpolation_error())},
        {"interpolation_bound_px", json_number(sampling.max_interpolation_error_px)},
    };
    kv.insert(kv.end(), more.begin(), more.end());
  }
  os << "{";
  for (std::size_t i = 0; i < kv.size(); ++i)
    os << (i ? ", " : "") << json_string(kv[i].first) << ": " << kv[i].second;
  os << "}\n";
}

void print_summary(std::ostream& os, const CapturePlan& plan, const Psf& psf,
                   const std::optional<ServoPlan>& servo, const ServoSampling& sampling) {
  const ExposureProfile& p = *plan.profile;
  os << std::setprecision(6);
  os << "profile " << p.name() << (plan.request.paper_timing ? " (paper timing: constant v_e "
                                                               "outside the window, not executable)"
                                                             : "")
     << "\n";
  os << "  window      tau " << p.tau() << " s, gamma " << p.gamma() << " mm, x_eps "
     << plan.request.x_eps << " mm\n";
  if (p.delta() > 0)
    os << "  gaussian    delta " << p.delta() << " mm, A " << p.amplitude() << " s/mm\n";
  os << "  speed       entry " << p.entry_speed() << " mm/s, min " << p.min_speed()
     << " mm/s, peak (window) " << plan.peak_speed_window << " mm/s, peak (move) "
     << plan.peak_speed << " mm/s\n";
  os << "  accel       entry " << plan.entry_accel << " mm/s^2, peak (window) "
     << plan.peak_accel_window << " mm/s^2, peak (move) " << plan.peak_accel << " mm/s^2\n";
  os << "  effort      E (window) " << plan.control_effort << " mm s^-1.5, E (move) "
     << plan.control_effort_move << " mm s^-1.5\n";
  os << "  timing      exposure " << plan.exposure_start << " .. " << plan.exposure_end
     << " s (centre " << plan.t_center << " s), t_f " << plan.t_final << " s\n";
  os << "  psf         " << psf.kernel.rows << " x " << psf.kernel.cols << " px at " << psf.px_per_mm
     << " px/mm, " << psf.angle_deg << " deg\n";
  os << "  move        " << plan.move.segments().size() << " segments"
     << (plan.executable ? "" : ", not executable") << "\n";
  if (servo) {
    const ServoTimeline& tl = servo->timeline;
    os << "  servo       T " << tl.period << " s, " << tl.ticks << " ticks, plan shifted "
       << tl.shift << " s: exposure " << tl.exposure_start() << " .. " << tl.exposure_end()
       << " s; interpolation error " << servo->interpolation_error << " mm ("
       << servo->interpolation_error * sampling.px_per_mm << " px, bound "
       << sampling.max_interpolation_error_px << " px)\n";
  }
}

void write_trajectory_csv(const std::string& path, const Trajectory& move, double dt) {
  const auto samples = move.sample(dt);  // checks dt
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot open " + path + " for writing");
  f << "t,x,v,a\n" << std::setprecision(12);
  for (const auto& s : samples) f << s.t << ',' << s.x << ',' << s.v << ',' << s.a << '\n';
  if (!f) throw std::runtime_error("cannot write " + path);
}

// The scene, noise and RL settings of --recommend and --profile optimal.
void resolve_design(Options& o) {
  DesignSettings& d = o.design;
  d.px_per_mm = o.px_per_mm;
  d.entry_speeds = parse_number_list("--entry-speeds", o.entry_speeds);
  d.model.boundary = parse_rl_boundary(o.boundary);
  d.model.predictor = parse_error_predictor(o.predictor);
  if (!o.scene.empty() && !o.scene_dir.empty())
    throw InvalidArgument("scene", "'" + o.scene + "'", "give --scene or --scene-dir, not both");
  const std::string source = o.scene.empty() ? o.scene_dir : o.scene;
  if (!source.empty()) {
    std::vector<cv::Mat> images;
    for (const auto& im : load_latent_images(collect_image_paths({source})))
      images.push_back(im.image);
    d.model.scene = fit_scene_statistics(images);
    d.model.frame = images.front().size();
  }
  if (!o.frame.empty()) d.model.frame = parse_size("--frame", o.frame);
  validate(d.model);
}

std::string cell(double v, const char* format) {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, format, v);
  return b;
}

void print_recommendation(std::ostream& os, const Options& o, const Recommendation& r) {
  const RestorationModel& m = o.design.model;
  const StageLimits& l = o.request.limits;
  os << "# recommendation: gamma " << o.request.profile.gamma << " mm, tau "
     << o.request.profile.tau << " s, " << o.px_per_mm << " px/mm; limits a_max " << l.a_max
     << ", v_max " << l.v_max << ", v_min " << l.v_min << ", j_max " << l.j_max
     << " (0 = none), t_final_max " << o.design.t_final_max << " s\n"
     << "# noise sigma " << m.sigma << ", lambda " << m.lambda << "; scene " << describe(m.scene)
     << "; frame " << m.frame.width << "x" << m.frame.height << " px; RL " << m.iterations
     << " iterations, " << to_string(m.boundary) << " boundary; predictor "
     << to_string(m.predictor) << "\n";
  os << "# a_move / a_window: peak |acceleration| of the whole move / of the exposure window, "
        "mm/s^2; E: control effort of the window (eq. 15)\n";
  char line[512];
  std::snprintf(line, sizeof line, "%-14s %7s %-24s %8s %10s %10s %11s %13s  %s\n", "profile",
                "v_e", "feasible", "t_f_s", "a_move", "a_window", "E_mm_s1.5", "predicted_mse",
                "pick");
  os << line;
  std::vector<std::string> notes;
  for (std::size_t i = 0; i < r.candidates.size(); ++i) {
    const Candidate& c = r.candidates[i];
    std::string feasible = "yes";
    if (!c.feasible) {
      notes.push_back(candidate_label(c) + ": " + c.reason);
      feasible = c.binding + " [" + std::to_string(notes.size()) + "]";
    }
    std::snprintf(line, sizeof line, "%-14s %7s %-24s %8s %10s %10s %11s %13s  %s\n",
                  c.profile.c_str(), cell(c.entry_speed, "%.4g").c_str(), feasible.c_str(),
                  c.feasible ? cell(c.t_final, "%.4f").c_str() : "-",
                  c.feasible ? cell(c.peak_accel, "%.1f").c_str() : "-",
                  c.feasible ? cell(c.peak_accel_window, "%.1f").c_str() : "-",
                  c.feasible ? cell(c.control_effort, "%.4g").c_str() : "-",
                  c.feasible ? cell(c.predicted.mse, "%.4e").c_str() : "-",
                  static_cast<int>(i) == r.pick ? "<- pick" : "");
    os << line;
  }
  for (std::size_t k = 0; k < notes.size(); ++k) os << "  [" << k + 1 << "] " << notes[k] << "\n";
  os << (r.pick >= 0 ? "pick: " : "no pick: ") << r.reason << "\n";
}

void print_recommendation_json(std::ostream& os, const Recommendation& r) {
  os << "{\"pick\": " << r.pick << ", \"reason\": " << json_string(r.reason)
     << ", \"candidates\": [";
  for (std::size_t i = 0; i < r.candidates.size(); ++i) {
    const Candidate& c = r.candidates[i];
    os << (i ? ", " : "") << "{\"profile\": " << json_string(c.profile)
       << ", \"entry_speed_mm_s\": " << json_number(c.entry_speed)
       << ", \"window_entry_speed_mm_s\": " << json_number(c.feasible ? c.window_entry_speed : NAN)
       << ", \"feasible\": " << (c.feasible ? "true" : "false")
       << ", \"binding\": " << json_string(c.binding) << ", \"nearest\": " << json_string(c.nearest)
       << ", \"reason\": " << json_string(c.reason)
       << ", \"t_final_s\": " << json_number(c.feasible ? c.t_final : NAN)
       << ", \"peak_accel_mm_s2\": " << json_number(c.feasible ? c.peak_accel : NAN)
       << ", \"peak_accel_window_mm_s2\": " << json_number(c.feasible ? c.peak_accel_window : NAN)
       << ", \"control_effort\": " << json_number(c.feasible ? c.control_effort : NAN)
       << ", \"min_speed_mm_s\": " << json_number(c.feasible ? c.min_speed : NAN)
       << ", \"predicted_mse\": " << json_number(c.feasible ? c.predicted.mse : NAN)
       << ", \"pick\": " << (static_cast<int>(i) == r.pick ? "true" : "false") << "}";
  }
  os << "]}\n";
}

// The paper's Table I captures: every profile at v_e = 25, 50, 100 mm/s with the other
// settings from the command line. Infeasible combinations print their reason.
void print_table(std::ostream& os, const Options& o) {
  os << "# gamma " << o.request.profile.gamma << " mm, tau " << o.request.profile.tau
     << " s, x0 " << o.request.x0 << ", x_eps " << o.request.x_eps << ", xf " << o.request.xf
     << " mm, " << o.px_per_mm << " px/mm; t_f = executable move from rest"
     << (o.request.limits.a_max > 0 ? "" : " (no a_max: acceleration spread over the approach)")
     << ", t_f paper = constant v_e outside the window\n";
  char line[512];
  std::snprintf(line, sizeof line, "%-14s %6s %10s %10s %8s %9s %11s %11s %12s %5s\n", "profile",
                "v_e", "delta_mm", "A_s_mm", "t_f_s", "t_f_paper", "v_min_mm_s", "E_mm_s1.5",
                "a_peak_mm_s2", "psf");
  os << line;
  for (const std::string& name : profile_names()) {
    if (name == "table" || name == "optimal") continue;  // need samples (--recommend designs)
    for (double v_e : {25.0, 50.0, 100.0}) {
      CaptureRequest r = o.request;
      r.profile.name = name;
      r.profile.entry_speed = v_e;
      r.profile.delta = 0;
      try {
        CapturePlan plan = plan_capture(r);
        r.paper_timing = true;
        const double tf_paper = plan_capture(r).t_final;
        const Psf psf = psf_from_profile(*plan.profile, o.px_per_mm, o.angle_deg);
        const ExposureProfile& p = *plan.profile;
        // delta and A exist only for Gaussian RTDs.
        char delta[32] = "-", amp[32] = "-";
        if (p.delta() > 0) std::snprintf(delta, sizeof delta, "%.6f", p.delta());
        if (p.amplitude() > 0) std::snprintf(amp, sizeof amp, "%.6f", p.amplitude());
        std::snprintf(line, sizeof line, "%-14s %6.0f %10s %10s %8.4f %9.4f %11.4f %11.4f %12.2f %5d\n",
                      name.c_str(), v_e, delta, amp, plan.t_final, tf_paper, p.min_speed(),
                      plan.control_effort, plan.peak_accel_window, psf.kernel.cols);
        os << line;
      } catch (const std::exception& e) {
        std::snprintf(line, sizeof line, "%-14s %6.0f infeasible: ", name.c_str(), v_e);
        os << line << e.what() << "\n";
      }
    }
  }
}

int run(int argc, char** argv) {
  Options o;
  po::options_description capture("Capture (defaults: the paper's Table I)"), limits("Stage limits"),
      design("Recommendation and the optimal profile (predicted restoration error)"),
      output("Output"), all("erfinv_plan: plan an inverse-error-function exposure capture");
  add_capture_options(capture, o);
  add_limit_options(limits, o);
  add_design_options(design, o);
  add_output_options(output, o);
  all.add_options()("help,h", "show this help");
  all.add(capture).add(limits).add(design).add(output);
  po::variables_map vm;
  if (!tool::parse(argc, argv, all, vm)) return 0;

  ProfileSpec& spec = o.request.profile;
  if (vm.count("delta")) {
    if (!vm["entry-speed"].defaulted())
      throw InvalidArgument("delta", vm["delta"].as<double>(),
                            "give either --delta or --entry-speed, not both");
    spec.delta = vm["delta"].as<double>();
    spec.entry_speed = 0;
  }
  for (const char* file : {"trajectory", "psf", "step-times"})
    if (vm.count(file) && vm[file].as<std::string>().empty())
      throw tool::UsageError(std::string("--") + file + " needs a file name (got \"\")");
  if (o.table && o.json)
    throw tool::UsageError("--table prints a text table; it has no --json form (drop one)");
  require_positive("px_per_mm", o.px_per_mm);
  require_finite("angle_deg", o.angle_deg);
  require_positive("dt", o.dt);

  if (o.table) {
    print_table(std::cout, o);
    return 0;
  }
  if (o.recommend) {
    resolve_design(o);
    const Recommendation r = recommend(recommendation_request(o.request, o.design));
    if (o.json)
      print_recommendation_json(std::cout, r);
    else
      print_recommendation(std::cout, o, r);
    return r.pick >= 0 ? 0 : 1;
  }
  std::string designed;
  if (is_designed_profile(o.request.profile)) {  // optimal without samples: design it here
    resolve_design(o);
    const DesignedCapture d = design_capture(o.request, o.design);
    o.request = d.request;
    designed = d.summary;
  }
  const CapturePlan plan = plan_capture(o.request);
  const Psf psf = psf_from_profile(*plan.profile, o.px_per_mm, o.angle_deg);
  if (!o.trajectory_csv.empty()) write_trajectory_csv(o.trajectory_csv, plan.move, o.dt);
  if (!o.psf_file.empty()) write_kernel(o.psf_file, psf.kernel);
  if (!o.step_times_csv.empty()) {
    if (!vm.count("steps-per-mm"))
      throw InvalidArgument("steps_per_mm", NAN, "--step-times needs --steps-per-mm");
    require_positive("steps_per_mm", o.steps_per_mm);
    DriveConfig drive;
    drive.steps_per_mm = o.steps_per_mm;
    write_step_times_csv(o.step_times_csv, build_step_schedule(plan, drive), plan.request.t0);
  }
  std::optional<ServoPlan> servo;
  if (vm.count("servo-period")) {
    o.servo.px_per_mm = o.px_per_mm;
    require_in_range("servo_lead_periods", o.servo_lead_periods, 0.0, 100.0);
    o.servo.position_lead = o.servo_lead_periods * o.servo.period;
    if (!plan.executable)
      throw InvalidArgument("paper_timing", 1, "cannot be streamed (it starts and ends at speed v_e)");
    check_interpolation_error(plan.peak_accel, o.servo);  // checks the period too
    ServoPlan sp;
    sp.timeline = servo_timeline(plan.move, o.servo,
                                 ExposureWindow{plan.exposure_start, plan.exposure_end, plan.request.x_eps});
    sp.interpolation_error = interpolation_error_bound(plan.peak_accel, o.servo.period);
    if (!o.hal_samples_csv.empty())
      write_servo_samples_csv(o.hal_samples_csv, servo_samples(plan.move, sp.timeline, o.servo),
                              plan.request.t0);
    servo = sp;
  } else if (!o.hal_samples_csv.empty()) {
    throw InvalidArgument("servo_period", NAN, "--hal-samples needs --servo-period");
  }
  if (o.json)
    print_json(std::cout, plan, psf, designed, servo, o.servo);
  else {
    print_summary(std::cout, plan, psf, servo, o.servo);
    if (!designed.empty()) std::cout << "  design      " << designed << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return tool::main("erfinv_plan", [&] { return run(argc, argv); });
}
