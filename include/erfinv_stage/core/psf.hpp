// The motion-blur PSF: the RTD integrated over each pixel, divided by tau (docs/MATH.md §7).
// 1-D kernel (1 x N, N odd) at 0 degrees; 2-D otherwise. Centre pixel c = (N-1)/2 is centred
// on x_eps; pixel k covers [(k-c-1/2)/px_per_mm, (k-c+1/2)/px_per_mm] mm around it.
// Positive x maps to increasing column; angle_deg rotates that direction in the image, from
// +columns towards +rows (image coordinates: 90 deg = down the columns, a column kernel).
// The 2-D kernel is the same definition on the pixel grid: the motion is a line through the
// kernel centre, and each pixel holds the residence time of the part of that line inside its
// square (exact, by differencing the CDF at the line's crossings of the pixel edges). So it
// sums to 1, and at 0 deg it is exactly the 1-D row kernel.
#pragma once

#include <opencv2/core.hpp>

#include <functional>
#include <string>
#include <vector>

#include "erfinv_stage/core/exposure_profile.hpp"
#include "erfinv_stage/core/trajectory.hpp"

namespace erfinv_stage {

enum class PsfSource { Expected = 0, Executed = 1, Measured = 2 };
std::string to_string(PsfSource source);

struct Psf {
  cv::Mat kernel;  // CV_32F, sums to 1
  double px_per_mm = 0;
  double angle_deg = 0;
  PsfSource source = PsfSource::Expected;
};

// Exact: residence_cdf differenced at pixel edges.
Psf psf_from_profile(const ExposureProfile& profile, double px_per_mm, double angle_deg = 0.0,
                     PsfSource source = PsfSource::Expected);

// The same rasteriser for any residence CDF on [-gamma, gamma] (time spent at y' <= y, s; 0 at
// -gamma, its total at gamma): for a design that is not a profile yet (the RTD optimiser, which
// differentiates through it and asks for a CV_64F kernel). Throws InvalidArgument when the CDF
// holds no time.
Psf psf_from_residence_cdf(const std::function<double(double)>& cdf, double gamma,
                           double px_per_mm, double angle_deg = 0.0,
                           PsfSource source = PsfSource::Expected, int depth = CV_32F);

// From a sampled trajectory (commanded, executed or measured): positions x (mm) at times t (s),
// restricted to [t_begin, t_end], centred on x_eps. Linear interpolation between samples.
Psf psf_from_samples(const std::vector<double>& t, const std::vector<double>& x, double t_begin,
                     double t_end, double x_eps, double px_per_mm, double angle_deg = 0.0,
                     PsfSource source = PsfSource::Measured);
// The same from trajectory states (their t and x).
Psf psf_from_samples(const std::vector<TrajectoryState>& samples, double t_begin, double t_end,
                     double x_eps, double px_per_mm, double angle_deg = 0.0,
                     PsfSource source = PsfSource::Measured);

// Throws InvalidArgument unless the kernel is non-empty, single-channel float, finite,
// non-negative and sums to 1 within `tolerance`.
void validate_psf(const cv::Mat& kernel, double tolerance = 1e-4);

// The sum of a kernel's taps, after the checks every PSF user needs: throws InvalidArgument
// (parameter "psf kernel size", "psf kernel type" or "psf kernel(r, c)") unless the kernel is
// non-empty, single-channel, and every tap is finite and >= 0. validate_psf() then requires the
// sum to be 1; Richardson-Lucy normalises by it.
double psf_tap_sum(const cv::Mat& kernel);

}  // namespace erfinv_stage
