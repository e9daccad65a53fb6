// The derivative of sampled values, dy/dt, the one estimator the package uses (the stage driver's
// executed trajectory, the motion estimator's measured one; and d2y/dt2 by applying it twice).
//
// Rule (numpy.gradient's first-order edges): inside, the central secant over the two
// neighbours, (y[i+1] - y[i-1]) / (t[i+1] - t[i-1]); at the ends, the one-sided secant to the
// single neighbour, (y[1] - y[0]) / (t[1] - t[0]) and (y[n-1] - y[n-2]) / (t[n-1] - t[n-2]). The
// ends are thus estimated from the samples, never set to 0: a measured window starts and ends
// moving. For evenly spaced samples the inside is the second-order central difference.
#pragma once

#include <vector>

namespace erfinv_stage {

// One value per sample; a single sample has derivative 0, none gives none. Throws
// InvalidArgument unless y.size() == t.size() and t is strictly increasing.
std::vector<double> finite_difference(const std::vector<double>& t, const std::vector<double>& y);

}  // namespace erfinv_stage
