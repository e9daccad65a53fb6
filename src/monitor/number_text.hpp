// Numbers as the monitor's legends and report row show them: `digits` significant digits,
// "-" when not finite.
#pragma once

#include <cmath>
#include <sstream>
#include <string>

namespace erfinv_stage {

inline std::string number_text(double v, int digits = 3) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream os;
  os.precision(digits);
  os << v;
  return os.str();
}

}  // namespace erfinv_stage
