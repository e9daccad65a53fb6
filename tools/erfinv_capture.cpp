// erfinv_capture: asks the capture coordinator for one capture per profile, prints one table
// and writes a JSON report. The client behind scripts/demo; usable against the lab stack too.
// --plots DIR also listens to the capture's topics, as the rviz Capture Monitor panel does, and
// writes its four plots of each capture as PNG (<profile>_position.png, _speed, _lateness,
// _psf), drawn by the panel's own code off screen: a capture can be looked at without rviz.
// A second table gives each capture's phase times (the report's phase_ms), and the last line
// the capture latency: exposure end -> restored image published, per capture and p50.
//
//   rosrun erfinv_stage erfinv_capture --profiles linear,parabolic,erfinv,dwell --out out
//   rosrun erfinv_stage erfinv_capture --profiles erfinv --plots plots
#include "erfinv_stage/ros/messages.hpp"

#include <actionlib/client/simple_action_client.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <QApplication>

#include <boost/algorithm/string.hpp>
#include <boost/program_options.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "erfinv_stage/monitor/capture_monitor.hpp"
#include "erfinv_stage/monitor_view/plot_export.hpp"
#include "erfinv_stage/ros/capture_action.hpp"
#include "erfinv_stage/ros/capture_monitor_feed.hpp"
#include "erfinv_stage/ros/conversions.hpp"
#include "tool_main.hpp"

namespace po = boost::program_options;
using Client = actionlib::SimpleActionClient<erfinv_stage::CaptureAction>;
using erfinv_stage::tool::json_number;
using erfinv_stage::tool::json_string;

namespace {

std::string cell(double v, int precision = 4) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream os;
  os << std::setprecision(precision) << v;
  return os.str();
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "erfinv_capture", ros::init_options::AnonymousName);
  std::string profiles, out, action, boundary, plots;
  double entry_speed, gamma, tau, x0, xf, x_eps, timeout;
  int iterations;
  bool no_refine = false, no_images = false;
  po::options_description opts("erfinv_capture options");
  opts.add_options()("help,h", "show this help")(
      "profiles", po::value(&profiles)->default_value("linear,parabolic,erfinv,dwell"),
      "comma list of profiles, one capture each")(
      "entry-speed", po::value(&entry_speed)->default_value(50.0), "v_e, mm/s")(
      "gamma", po::value(&gamma)->default_value(3.0), "window half-length, mm")(
      "tau", po::value(&tau)->default_value(0.5), "exposure, s")(
      "x0", po::value(&x0)->default_value(0.0), "start, mm")(
      "xf", po::value(&xf)->default_value(120.0), "end, mm")(
      "x-eps", po::value(&x_eps)->default_value(60.0), "exposure position, mm")(
      "iterations", po::value(&iterations)->default_value(30), "Richardson-Lucy iterations")(
      "boundary", po::value(&boundary)->default_value(""), "RL boundary (default: coordinator's)")(
      "no-refine", po::bool_switch(&no_refine), "restore with the expected PSF only")(
      "out", po::value(&out)->default_value(""), "folder for report.json and images")(
      "no-images", po::bool_switch(&no_images), "with --out: report.json only, no images saved")(
      "plots", po::value(&plots)->default_value(""),
      "folder for the Capture Monitor's plots of each capture (PNG)")(
      "action", po::value(&action)->default_value("coordinator/capture"), "capture action")(
      "timeout", po::value(&timeout)->default_value(120.0), "seconds per capture");
  return erfinv_stage::tool::main("erfinv_capture", [&] {
    po::variables_map vm;
    if (!erfinv_stage::tool::parse(argc, argv, opts, vm)) return 0;
    std::vector<std::string> names;
    boost::split(names, profiles, boost::is_any_of(","), boost::token_compress_on);

    // --plots: the panel's model fed from the topics on a queue of our own, pumped while waiting.
    std::unique_ptr<QApplication> app;
    ros::CallbackQueue monitor_queue;
    erfinv_stage::CaptureMonitor monitor;
    std::unique_ptr<erfinv_stage::CaptureMonitorFeed> feed;
    if (!plots.empty()) {
      setenv("QT_QPA_PLATFORM", "offscreen", 0);  // no display needed (a given one is kept)
      app = std::make_unique<QApplication>(argc, argv);
      ros::NodeHandle nh;
      nh.setCallbackQueue(&monitor_queue);
      feed = std::make_unique<erfinv_stage::CaptureMonitorFeed>(nh, erfinv_stage::CaptureMonitorTopics(),
                                                                 monitor);
    }
    const auto wait_for_result = [&](Client& c, double seconds) {
      if (!feed) return c.waitForResult(ros::Duration(seconds));
      const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
      while (ros::ok() && ros::WallTime::now() < end) {
        if (c.waitForResult(ros::Duration(0.02))) return true;
        monitor_queue.callAvailable(ros::WallDuration(0.02));
      }
      return false;
    };

    Client client(action, true);
    if (!client.waitForServer(ros::Duration(30.0))) {
      std::cerr << "erfinv_capture: action " << action << " is not available after 30 s\n";
      return 1;
    }

    std::vector<erfinv_stage::CaptureReport> reports;
    bool all_ok = true;
    for (const std::string& name : names) {
      erfinv_stage::CaptureGoal goal;
      goal.spec.profile = name;
      goal.spec.x0 = x0;
      goal.spec.xf = xf;
      goal.spec.x_eps = x_eps;
      goal.spec.tau = tau;
      goal.spec.gamma = gamma;
      goal.spec.entry_speed = entry_speed;
      goal.refine_psf = !no_refine;
      goal.iterations = static_cast<uint32_t>(iterations);
      goal.boundary = boundary;
      if (!out.empty() && !no_images) goal.save_dir = (std::filesystem::path(out) / name).string();
      client.sendGoal(goal);
      if (!wait_for_result(client, timeout)) {
        client.cancelGoal();
        client.waitForResult(ros::Duration(10.0));
        std::cerr << "erfinv_capture: " << name << " did not finish within " << timeout << " s\n";
      }
      auto result = client.getResult();
      erfinv_stage::CaptureReport report = result ? result->report : erfinv_stage::CaptureReport();
      if (report.profile.empty()) report.profile = name;
      if (!report.success) {
        all_ok = false;
        std::cerr << "erfinv_capture: " << name << " failed: " << report.message << "\n";
      }
      for (const std::string& retry : report.retries)
        std::cerr << "erfinv_capture: " << name << " RETRIED: " << retry << "\n";
      reports.push_back(report);
      if (feed) {
        // The last messages (latched report, late PSF) may still be on their way.
        for (int i = 0; i < 25; ++i) monitor_queue.callAvailable(ros::WallDuration(0.02));
        if (!report.trajectory_id.empty()) monitor.set_report(erfinv_stage::to_monitor(report));
        if (feed->messages() == 0 || monitor.capture_id() != report.trajectory_id)
          std::cerr << "erfinv_capture: " << name << ": the plots may miss messages (capture "
                    << monitor.capture_id() << " on the topics, " << feed->messages() << " taken)\n";
        for (const std::string& path : erfinv_stage::write_plot_pngs(monitor.plots(), plots, name + "_"))
          std::printf("plot: %s\n", path.c_str());
      }
    }

    std::printf("\n%-10s %9s %7s %10s %9s %5s %12s %12s %12s %12s %9s %s\n", "profile", "delta_mm",
                "t_f_s", "E", "p99_us", "tries", "mse_blurred", "mse_planned", "mse_executed",
                "mse_chosen", "L1_ex_pl", "psf_used (why)");
    for (const auto& r : reports) {
      std::printf("%-10s %9s %7s %10s %9s %5u %12s %12s %12s %12s %9s %s\n", r.profile.c_str(),
                  cell(r.delta, 6).c_str(), cell(r.t_final).c_str(),
                  cell(r.control_effort).c_str(), cell(r.timing.p99_us).c_str(), r.attempts,
                  cell(r.mse_blurred).c_str(), cell(r.mse_restored_expected).c_str(),
                  cell(r.mse_restored_executed).c_str(), cell(r.mse_restored_refined).c_str(),
                  cell(r.psf_l1_executed_vs_planned, 4).c_str(),
                  r.success ? (r.psf_used + (r.psf_l1_exceeded ? " [L1 over bound]" : "") + " (" +
                               r.psf_used_reason + ")").c_str()
                            : ("FAILED: " + r.message).c_str());
    }

    // Phase times, ms (ROS time; the exposure end is the stage driver's stamp).
    std::printf("\n%-10s", "phase_ms");
    for (const auto& [name, ms] : erfinv_stage::named_phase_times(erfinv_stage::CapturePhaseTimes()))
      std::printf(" %*s", std::max<int>(8, static_cast<int>(name.size())), name.c_str());
    std::printf("\n");
    std::vector<double> latency;
    for (const auto& r : reports) {
      std::printf("%-10s", r.profile.c_str());
      for (const auto& [name, ms] : erfinv_stage::named_phase_times(r.phase_ms))
        std::printf(" %*s", std::max<int>(8, static_cast<int>(name.size())), cell(ms, 4).c_str());
      std::printf("\n");
      if (r.success && std::isfinite(r.phase_ms.exposure_end_to_restored))
        latency.push_back(r.phase_ms.exposure_end_to_restored);
    }
    std::sort(latency.begin(), latency.end());
    std::printf("capture latency (exposure end -> restored published, %s): ",
                no_refine ? "no refinement" : "with refinement");
    if (latency.empty()) {
      std::printf("none (no capture succeeded)\n");
    } else {
      std::printf("p50 %s ms, max %s ms over %zu captures\n",
                  cell(0.5 * (latency[(latency.size() - 1) / 2] + latency[latency.size() / 2]), 4).c_str(), cell(latency.back(), 4).c_str(),
                  latency.size());
    }

    if (!out.empty()) {
      std::filesystem::create_directories(out);
      const std::string path = (std::filesystem::path(out) / "report.json").string();
      std::ofstream f(path);
      f << "{\"entry_speed_mm_s\": " << json_number(entry_speed)
        << ", \"gamma_mm\": " << json_number(gamma) << ", \"tau_s\": " << json_number(tau)
        << ", \"captures\": [";
      for (std::size_t i = 0; i < reports.size(); ++i) {
        const auto& r = reports[i];
        f << (i ? ",\n  " : "\n  ") << "{\"profile\": " << json_string(r.profile)
          << ", \"success\": " << (r.success ? "true" : "false")
          << ", \"message\": " << json_string(r.message)
          << ", \"trajectory_id\": " << json_string(r.trajectory_id)
          << ", \"delta_mm\": " << json_number(r.delta)
          << ", \"t_final_s\": " << json_number(r.t_final)
          << ", \"control_effort\": " << json_number(r.control_effort)
          << ", \"lateness_p50_us\": " << json_number(r.timing.p50_us)
          << ", \"lateness_p99_us\": " << json_number(r.timing.p99_us)
          << ", \"lateness_max_us\": " << json_number(r.timing.max_us)
          << ", \"attempts\": " << r.attempts << ", \"retries\": [";
        for (std::size_t k = 0; k < r.retries.size(); ++k)
          f << (k ? ", " : "") << json_string(r.retries[k]);
        f << "]"
          << ", \"mse_blurred\": " << json_number(r.mse_blurred)
          << ", \"mse_restored_expected\": " << json_number(r.mse_restored_expected)
          << ", \"mse_restored_executed\": " << json_number(r.mse_restored_executed)
          << ", \"mse_restored_refined\": " << json_number(r.mse_restored_refined)
          << ", \"psf_used\": " << json_string(r.psf_used)
          << ", \"psf_used_reason\": " << json_string(r.psf_used_reason)
          << ", \"psf_l1_executed_vs_planned\": " << json_number(r.psf_l1_executed_vs_planned)
          << ", \"psf_l1_exceeded\": " << (r.psf_l1_exceeded ? "true" : "false")
          << ", \"unobservable\": [";
        for (std::size_t k = 0; k < r.unobservable.size(); ++k)
          f << (k ? ", " : "") << json_string(r.unobservable[k]);
        f << "], \"psf_sources\": [";
        for (std::size_t k = 0; k < r.psf_sources.size(); ++k)
          f << (k ? ", " : "") << json_string(r.psf_sources[k]);
        f << "], \"saved_files\": [";
        for (std::size_t k = 0; k < r.saved_files.size(); ++k)
          f << (k ? ", " : "") << json_string(r.saved_files[k]);
        f << "], \"phase_ms\": {";
        bool first = true;
        for (const auto& [name, ms] : erfinv_stage::named_phase_times(r.phase_ms)) {
          f << (first ? "" : ", ") << json_string(name) << ": " << json_number(ms);
          first = false;
        }
        f << "}}";
      }
      f << "\n]}\n";
      std::printf("\nreport: %s\n", path.c_str());
    }
    return all_ok ? 0 : 1;
  });
}
