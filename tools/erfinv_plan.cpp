// erfinv_plan: plans one capture (profile, whole stage move, PSF) and reports it, or prints the
// paper's Table I comparison of every profile (--table).
//
//   erfinv_plan --profile erfinv --gamma 3 --entry-speed 50 --paper-timing --json
//
// Limits are off unless given. A bad or infeasible request exits non-zero with one line on
// stderr naming the parameter, its value and the bound.
#include <boost/program_options.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/core/profile_factory.hpp"
#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/image_io.hpp"
#include "erfinv_stage/core/psf.hpp"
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
};

void add_capture_options(po::options_description& d, Options& o) {
  ProfileSpec& p = o.request.profile;
  p.entry_speed = 50.0;  // Table I
  d.add_options()
      ("profile", po::value(&p.name)->default_value(p.name),
       "exposure profile: linear, parabolic, erfinv, dwell, uniform, gaussian, parabolic_rtd")
      ("x0", po::value(&o.request.x0)->default_value(o.request.x0), "start position, mm")
      ("xf", po::value(&o.request.xf)->default_value(o.request.xf), "end position, mm")
      ("x-eps", po::value(&o.request.x_eps)->default_value(o.request.x_eps), "exposure centre, mm")
      ("t0", po::value(&o.request.t0)->default_value(o.request.t0), "start time, s")
      ("tau", po::value(&p.tau)->default_value(p.tau), "exposure duration, s")
      ("gamma", po::value(&p.gamma)->default_value(p.gamma), "window half-length, mm")
      ("entry-speed", po::value(&p.entry_speed)->default_value(p.entry_speed),
       "speed at the window edges v_e, mm/s")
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
      ("travel-min", po::value(&l.travel_min), "lowest reachable position, mm (default: none)")
      ("travel-max", po::value(&l.travel_max), "highest reachable position, mm (default: none)");
}

void add_output_options(po::options_description& d, Options& o) {
  d.add_options()
      ("steps-per-mm", po::value(&o.steps_per_mm),
       "drive resolution for --step-times: motor steps/rev x microsteps / lead, steps/mm")
      ("step-times", po::value(&o.step_times_csv),
       "write the exact step schedule to FILE.csv: index,t_s,x_mm,dir (t_s from t0, when the "
       "carriage reaches x_mm, its position after the step)")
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

void print_json(std::ostream& os, const CapturePlan& plan, const Psf& psf) {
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
  os << "{";
  for (std::size_t i = 0; i < kv.size(); ++i)
    os << (i ? ", " : "") << json_string(kv[i].first) << ": " << kv[i].second;
  os << "}\n";
}

void print_summary(std::ostream& os, const CapturePlan& plan, const Psf& psf) {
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
}

void write_trajectory_csv(const std::string& path, const Trajectory& move, double dt) {
  const auto samples = move.sample(dt);  // checks dt
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot open " + path + " for writing");
  f << "t,x,v,a\n" << std::setprecision(12);
  for (const auto& s : samples) f << s.t << ',' << s.x << ',' << s.v << ',' << s.a << '\n';
  if (!f) throw std::runtime_error("cannot write " + path);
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
    if (name == "table") continue;  // needs a user table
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
      output("Output"), all("erfinv_plan: plan an inverse-error-function exposure capture");
  add_capture_options(capture, o);
  add_limit_options(limits, o);
  add_output_options(output, o);
  all.add_options()("help,h", "show this help");
  all.add(capture).add(limits).add(output);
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
  if (o.json)
    print_json(std::cout, plan, psf);
  else
    print_summary(std::cout, plan, psf);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return tool::main("erfinv_plan", [&] { return run(argc, argv); });
}
