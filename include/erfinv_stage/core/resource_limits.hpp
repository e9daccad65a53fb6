// The most one request may allocate, in one place. Every tool, service and action checks a
// request against these caps BEFORE it allocates, and the error names the count, the cap and
// what to change (require_within_cap). A real capture is far below each cap: 120 mm at 160
// steps/mm is 19200 steps; a 1936 x 1216 sensor is 2.4 Mpx; a 6 mm window at 100 px/mm is 600
// PSF taps.
#pragma once

#include <cstddef>
#include <string>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {
namespace limits {

// Samples of one sampled trajectory in memory (TrajectoryState: 32 bytes, so 320 MB).
constexpr std::size_t kTrajectorySamples = 10000000;
// Samples of one trajectory message (t, x, v, a: 32 bytes each, so 64 MB on the wire).
constexpr std::size_t kMessageSamples = 2000000;
// Pixels of one PSF kernel (rows x cols), expected, measured or read from a file.
constexpr std::size_t kPsfTaps = 4000000;
// Steps of one move (a schedule holds ~25 bytes per step, its execution record 64).
constexpr std::size_t kSteps = 10000000;
// Pixels of one image (file, message, mock sensor), width x height.
constexpr std::size_t kImagePixels = 64000000;
// Side of one image, pixels.
constexpr int kImageSide = 65536;
// Richardson-Lucy iterations of one restoration.
constexpr int kIterations = 100000;
// Residence-time histogram bins.
constexpr std::size_t kResidenceBins = 10000000;

}  // namespace limits

// Throws InvalidArgument when `count` (a double: it may be computed before any cast could
// overflow, and may be NaN or inf) is above `cap`: "<what> = <count> is invalid: must be <=
// <cap> (the cap on one request; <hint>)".
inline void require_within_cap(const std::string& what, double count, std::size_t cap,
                               const std::string& hint) {
  if (!(count <= static_cast<double>(cap)))
    throw InvalidArgument(what, count,
                          "must be <= " + number(static_cast<double>(cap)) +
                              " (the cap on one request; " + hint + ")",
                          static_cast<double>(cap));
}

}  // namespace erfinv_stage
