// One row of the camera's digitisation (camera_model.hpp, quantize): saturate at 1, clip at 0,
// round to the nearest of `levels` steps. Shared by quantize() and the fused noise pass so that
// both give the same bits.
#pragma once

#include <algorithm>

namespace erfinv_stage {

// Adding and subtracting 1.5 * 2^52 rounds a double of magnitude below 2^51 to the nearest
// integer, ties to even (std::nearbyint in the default rounding mode), in a loop the compiler
// vectorises (nearbyint it does not, without SSE4.1).
constexpr double kRoundToInteger = 6755399441055744.0;

inline double round_to_integer(double x) { return (x + kRoundToInteger) - kRoundToInteger; }

// in may be out. NaN is the caller's to refuse (it passes through).
inline void quantize_row(const float* in, float* out, int n, double levels) {
  for (int c = 0; c < n; ++c) {
    const double v = std::min(std::max(in[c], 0.0f), 1.0f);  // +-inf saturate
    out[c] = static_cast<float>(round_to_integer(v * levels) / levels);
  }
}

}  // namespace erfinv_stage
