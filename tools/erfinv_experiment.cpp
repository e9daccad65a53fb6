// erfinv_experiment: the paper's simulation experiment (Tables II-IV, Figs. 4-7) on your own
// images, with both Richardson-Lucy boundary models reported (docs/MATH.md §13).
//
//   erfinv_experiment IMAGES... [--crop 256x256] [--tables II,III,IV] [--boundary both]
//                     [--csv results.csv] [--json results.json] [--figures DIR]
//
// Exit status: 0 on success (infeasible configurations are rows of the result, not errors),
// 2 on bad options or input, 1 when an output cannot be written or the figures fail.
#include <boost/program_options.hpp>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "erfinv_stage/core/heap_retention.hpp"
#include "erfinv_stage/core/huge_page_allocator.hpp"
#include "erfinv_stage/design/scene_statistics.hpp"
#include "erfinv_stage/design/restoration_error.hpp"
#include "erfinv_stage/experiment/experiment_config.hpp"
#include "erfinv_stage/experiment/experiment_images.hpp"
#include "erfinv_stage/experiment/experiment_report.hpp"
#include "erfinv_stage/experiment/simulation_experiment.hpp"
#include "tool_main.hpp"

namespace po = boost::program_options;
namespace fs = std::filesystem;
using namespace erfinv_stage;

namespace {

// The figures script is installed (and copied in the devel space) beside this tool.
std::string default_figures_script() {
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  return ((error ? fs::path() : self.parent_path()) / "erfinv_figures.py").string();
}

std::string shell_quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

int main(int argc, char** argv) {
  use_huge_pages_for_large_images();  // a one-shot process: fewer first-touch faults
  retain_freed_heap_memory();         // freed image buffers are reused, not re-faulted
  ExperimentConfig cfg;
  std::vector<std::string> inputs;
  std::string crop, resize, entry_speeds = "25,50,100", gammas = "2,3,5",
                            sigmas = "0,0.001,0.005,0.01,0.05",
                            profiles = "linear,parabolic,erfinv,dwell", boundary = "both",
                            tables = "II,III,IV", csv, json, curves, figures,
                            script = default_figures_script(), python = "/usr/bin/python3",
                            scene, predictor = "rl";
  bool prior = false;
  po::options_description opts(
      "erfinv_experiment: reproduce the paper's simulation Tables II-IV and Figs. 4-7.\n"
      "Per configuration and profile: blur with the expected PSF (rows, symmetric boundary),\n"
      "eq. 5 noise with one noise field per image (common random numbers), clip, restore by\n"
      "Richardson-Lucy, clip, MSE/PSNR/SSIM vs the latent image (full frame and interior).\n"
      "Usage: erfinv_experiment [options] IMAGE_OR_DIR...\nOptions");
  opts.add_options()
      ("help,h", "show this help")
      ("images", po::value(&inputs)->multitoken(), "image files or directories (also positional)")
      ("crop", po::value(&crop), "centred crop WxH of every image (none by default)")
      ("resize", po::value(&resize), "resize every image (after --crop) to WxH (INTER_AREA)")
      ("px-per-mm", po::value(&cfg.px_per_mm)->default_value(cfg.px_per_mm), "magnification, px/mm")
      ("tau", po::value(&cfg.tau)->default_value(cfg.tau), "exposure duration, s")
      ("entry-speeds", po::value(&entry_speeds)->default_value(entry_speeds), "Table II sweep of v_e, mm/s")
      ("gammas", po::value(&gammas)->default_value(gammas), "Table III sweep of gamma, mm")
      ("sigmas", po::value(&sigmas)->default_value(sigmas), "Table IV sweep of the read-noise sigma")
      ("fixed-gamma", po::value(&cfg.fixed_gamma)->default_value(cfg.fixed_gamma), "gamma of Tables II and IV, mm")
      ("fixed-entry-speed", po::value(&cfg.fixed_entry_speed)->default_value(cfg.fixed_entry_speed), "v_e of Tables III and IV, mm/s")
      ("fixed-sigma", po::value(&cfg.fixed_sigma)->default_value(cfg.fixed_sigma), "sigma of Tables II and III")
      ("lambda", po::value(&cfg.lambda)->default_value(cfg.lambda), "shot-noise intensity (photo-electrons at full scale); 0 = no shot noise")
      ("profiles", po::value(&profiles)->default_value(profiles), "profiles to compare (linear, parabolic, erfinv, dwell, uniform, gaussian, parabolic_rtd, optimal, recommend)")
      ("a-max", po::value(&cfg.limits.a_max)->default_value(0.0), "stage acceleration limit, mm/s^2 (0 = none): profiles beyond it are infeasible rows")
      ("v-max", po::value(&cfg.limits.v_max)->default_value(0.0), "stage speed limit, mm/s (0 = none)")
      ("v-min", po::value(&cfg.limits.v_min)->default_value(0.0), "lowest speed allowed during the exposure, mm/s (0 = none; a platform that must keep moving)")
      ("scene", po::value(&scene), "image file or directory whose power spectrum the restoration-error model uses (default: the experiment's own images)")
      ("prior", po::bool_switch(&prior), "use the default natural-image spectrum instead of a fitted one")
      ("predictor", po::value(&predictor)->default_value(predictor), "restoration-error model: rl (linearised Richardson-Lucy, with the boundary term) or wiener")
      ("iterations", po::value(&cfg.iterations)->default_value(cfg.iterations), "Richardson-Lucy iterations")
      ("boundary", po::value(&boundary)->default_value(boundary), "RL boundary: zero, symmetric or both")
      ("seed", po::value(&cfg.seed)->default_value(cfg.seed), "seed of the noise fields")
      ("threads", po::value(&cfg.threads)->default_value(cfg.threads), "worker threads, 0 = all cores")
      ("tables", po::value(&tables)->default_value(tables), "tables to run: II, III, IV")
      ("csv", po::value(&csv), "write the results as CSV")
      ("json", po::value(&json), "write the results and the paired t-tests as JSON")
      ("curves", po::value(&curves), "write the profile curves (Figs. 4-7 data) as CSV")
      ("figures", po::value(&figures), "write Figs. 4-7 and MSE bar charts as PNG into this directory")
      ("figures-script", po::value(&script)->default_value(script), "the plotting script")
      ("python", po::value(&python)->default_value(python), "Python with matplotlib (Debian's)");
  po::positional_options_description pos;
  pos.add("images", -1);

  return tool::main("erfinv_experiment", [&] {
    po::variables_map vm;
    // Bad options and bad input (lists, sizes, image files) are usage errors (exit 2).
    const std::vector<LatentImage> images = tool::as_usage([&] {
      if (!tool::parse(argc, argv, opts, vm, pos)) return std::vector<LatentImage>();
      cfg.entry_speeds = parse_number_list("--entry-speeds", entry_speeds);
      cfg.gammas = parse_number_list("--gammas", gammas);
      cfg.sigmas = parse_number_list("--sigmas", sigmas);
      cfg.profiles = parse_name_list("--profiles", profiles);
      cfg.tables = parse_name_list("--tables", tables);
      if (boundary == "both")
        cfg.boundaries = {"zero", "symmetric"};
      else
        cfg.boundaries = parse_name_list("--boundary", boundary);
      validate(cfg);
      const cv::Size crop_size = crop.empty() ? cv::Size() : parse_size("--crop", crop);
      const cv::Size resize_size = resize.empty() ? cv::Size() : parse_size("--resize", resize);
      std::vector<LatentImage> loaded =
          load_latent_images(collect_image_paths(inputs), crop_size, resize_size);
      cfg.predictor = parse_error_predictor(predictor);
      if (prior && !scene.empty()) throw std::invalid_argument("give --scene or --prior, not both");
      if (prior || !scene.empty()) {
        cfg.scene_from_images = false;
        if (!scene.empty()) {
          std::vector<cv::Mat> scenes;
          for (const auto& im : load_latent_images(collect_image_paths({scene})))
            scenes.push_back(im.image);
          cfg.scene = fit_scene_statistics(scenes);
        }
      }
      validate(cfg);
      return loaded;
    });
    if (vm.count("help")) return 0;

    const auto start = std::chrono::steady_clock::now();
    const ExperimentResult result =
        tool::as_usage<std::invalid_argument>([&] { return run_experiment(cfg, images); });
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    print_tables(std::cout, result);
    std::cerr << "erfinv_experiment: " << images.size() << " images, " << result.rows.size()
              << " table rows, " << result.restorations << " RL restorations in " << seconds
              << " s\n";
    if (!figures.empty()) {
      fs::create_directories(figures);
      if (csv.empty()) csv = (fs::path(figures) / "results.csv").string();
      if (curves.empty()) curves = (fs::path(figures) / "profile_curves.csv").string();
    }
    if (!csv.empty()) write_csv(csv, result);
    if (!json.empty()) write_json(json, result);
    if (!curves.empty()) write_profile_curves(curves, cfg);
    if (!figures.empty()) {
      const std::string cmd = shell_quoted(python) + " " + shell_quoted(script) + " --results " +
                              shell_quoted(csv) + " --curves " + shell_quoted(curves) +
                              " --out " + shell_quoted(figures);
      if (std::system(cmd.c_str()) != 0)
        throw std::runtime_error("the figures script failed: " + cmd);
    }
    return 0;
  });
}