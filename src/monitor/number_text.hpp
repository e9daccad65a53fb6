// Numbers as the monitor's legends and report row show them: `digits` significant digits
// (whole numbers up to 1e6 in full: 2400, not 2.4e+03), "-" when not finite.
#pragma once

#include <cmath>
#include <sstream>
#include <string>

namespace erfinv_stage {

inline std::string number_text(double v, int digits = 3) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream os;
  if (std::fabs(v) >= 1000 && std::fabs(v) < 1e6) {
    os << std::fixed;
    os.precision(0);
    os << v;
    return os.str();
  }
  os.precision(digits);
  os << v;
  return os.str();
}

}  // namespace erfinv_stage
