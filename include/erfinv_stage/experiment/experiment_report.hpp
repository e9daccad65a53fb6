// Output of the simulation experiment: the paper's Tables II-IV as text (each block states its
// RL boundary mode and region), a CSV and a JSON file, and the profile curves behind
// Figs. 4-7 as CSV for tools/erfinv_figures.py.
#pragma once

#include <ostream>
#include <string>

#include "erfinv_stage/experiment/experiment_config.hpp"
#include "erfinv_stage/experiment/simulation_experiment.hpp"

namespace erfinv_stage {

// Paper names for the table headers ("erfinv" -> "Inverse Error"); others as given.
std::string profile_title(const std::string& profile);
// The paper's number format: 4 significant digits, "1.891E-2".
std::string paper_number(double v);

// Every selected table, for every boundary mode and region. Table IV adds the paper's
// Difference column (parabolic - erfinv) and the paired t-test's p of that difference when
// both profiles are run. Infeasible cells read "infeasible [k]" with the reason below, and
// recommend's cells "MSE [k]" with its pick below. Then the predictor's rank correlation
// with the measured MSE per boundary and region.
void print_tables(std::ostream& os, const ExperimentResult& result);

// Columns: table,boundary,region,gamma_mm,entry_speed_mm_s,sigma,profile,n,mse_mean,mse_std,
// then psnr_mean,psnr_std,ssim_mean,ssim_std,observed_mse_mean,observed_mse_std (the degraded
// input before RL),border_px,kernel_taps,delta_mm,status (ok|infeasible),reason (why
// infeasible; recommend's pick),predicted_mse (the restoration-error model's prediction).
void write_csv(const std::string& path, const ExperimentResult& result);
// The CSV's content per row, the per-image values, and every paired t-test, plus the
// configuration and the image list. Non-finite numbers are null.
void write_json(const std::string& path, const ExperimentResult& result);

// Columns: curve,profile,entry_speed_mm_s,gamma_mm,delta_mm,x,y with curve
//   rtd          x = y (mm from x_eps), y = tau_r (s/mm)                       (Fig. 4)
//   trajectory   x = t (s), y = x (mm), Table I move at constant v_e outside    (Fig. 5)
//   speed        x = t - t_c (s), y = xdot (mm/s) in the exposure window        (Fig. 6)
//   effort       x = delta (mm), y = E (mm s^-1.5), erfinv over a v_e sweep     (Fig. 7)
// for every profile of the config and every entry speed of its Table II sweep, at its fixed
// gamma. Profiles infeasible at a speed are left out. Throws std::runtime_error on I/O errors.
void write_profile_curves(const std::string& path, const ExperimentConfig& config);

}  // namespace erfinv_stage
