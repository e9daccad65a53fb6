// Dawson's integral D(x) = exp(-x^2) * integral_0^x exp(t^2) dt (Boost 1.74 has none).
// Needed for the erfinv profile's closed-form control effort (docs/MATH.md §4.5, eq. 15).
#pragma once

namespace erfinv_stage {

double dawson(double x);
// x - D(x) without the cancellation at small x (it is 2x^3/3 + O(x^5)).
double x_minus_dawson(double x);

}  // namespace erfinv_stage
