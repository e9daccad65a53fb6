// The simulation experiment of the paper (Sec. V-A, Tables II-IV): what to sweep and how.
// Each table is a sweep of one parameter with the other two held at the table's fixed values:
//   Table II:  v_e in entry_speeds, gamma = fixed_gamma, sigma = fixed_sigma
//   Table III: gamma in gammas,     v_e = fixed_entry_speed, sigma = fixed_sigma
//   Table IV:  sigma in sigmas,     gamma = fixed_gamma, v_e = fixed_entry_speed
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "erfinv_stage/core/capture_planner.hpp"
#include "erfinv_stage/design/scene_statistics.hpp"
#include "erfinv_stage/design/restoration_error.hpp"

namespace erfinv_stage {

struct ExperimentConfig {
  double px_per_mm = 8.0;  // magnification, px/mm
  double tau = 0.5;        // exposure, s
  std::vector<double> entry_speeds{25, 50, 100};           // Table II sweep, mm/s
  std::vector<double> gammas{2, 3, 5};                      // Table III sweep, mm
  std::vector<double> sigmas{0, 0.001, 0.005, 0.01, 0.05};  // Table IV sweep (read noise)
  double fixed_gamma = 3.0;         // mm (Tables II, IV)
  double fixed_entry_speed = 50.0;  // mm/s (Tables III, IV)
  double fixed_sigma = 0.002;       // Tables II, III
  double lambda = 0.0;              // shot-noise intensity of eq. 5; 0 = no shot noise
  std::vector<std::string> profiles{"linear", "parabolic", "erfinv", "dwell"};
  int iterations = 30;  // Richardson-Lucy
  std::vector<std::string> boundaries{"zero", "symmetric"};  // RL boundary modes
  std::uint64_t seed = 1;
  int threads = 0;  // 0 = all hardware threads
  std::vector<std::string> tables{"II", "III", "IV"};
  // Every profile is planned as the paper's Table I capture (x0 0, x_eps 60, xf 120 mm) within
  // these limits (a_max, v_max, v_min; default none): one the limits rule out is an infeasible
  // row naming the binding limit.
  StageLimits limits;
  // The restoration-error model behind the predicted_mse column, "optimal" and "recommend":
  // the scene spectrum is fitted to the experiment's own images unless given here.
  bool scene_from_images = true;
  SceneStatistics scene = natural_scene_prior();
  ErrorPredictor predictor = ErrorPredictor::RichardsonLucy;
};

// Profiles the experiment knows: the factory's, less "table" (it needs samples), plus
// "recommend" (the pick among default_candidates() at the row's entry speed, per RL boundary;
// its reason names the pick). "optimal" is designed per row and RL boundary.
std::vector<std::string> experiment_profile_names();

// One row of a table: the parameters every profile is evaluated at.
struct Configuration {
  std::string table;  // "II", "III" or "IV"
  double gamma = 0;        // mm
  double entry_speed = 0;  // mm/s
  double sigma = 0;
};

// Throws InvalidArgument (or std::invalid_argument for names) naming the bad value.
void validate(const ExperimentConfig& config);

// The rows of every selected table, in table order, then sweep order.
std::vector<Configuration> table_configurations(const ExperimentConfig& config);

// "25,50,100" -> {25, 50, 100}. Throws std::invalid_argument naming `option` and the bad
// item (empty list, empty item, not a number, trailing characters, NaN/inf).
std::vector<double> parse_number_list(const std::string& option, const std::string& text);
// "linear,erfinv" -> {"linear", "erfinv"} (spaces trimmed; no empty items, no duplicates).
std::vector<std::string> parse_name_list(const std::string& option, const std::string& text);

std::vector<std::string> table_names();  // {"II", "III", "IV"}

}  // namespace erfinv_stage
