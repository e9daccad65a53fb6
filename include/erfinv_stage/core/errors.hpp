// Errors for bad input. Every message names the parameter, its value and the bound, so a user
// (CLI, service, action) can fix the request without reading the code.
#pragma once

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace erfinv_stage {

// A request that cannot be carried out. `parameter`, `value` and `bound` are kept apart so
// that callers can report the nearest feasible value.
class InvalidArgument : public std::invalid_argument {
 public:
  InvalidArgument(std::string parameter, double value, std::string bound, double nearest = NAN)
      : std::invalid_argument(format(parameter, value, bound)),
        parameter_(std::move(parameter)), value_(value), bound_(std::move(bound)),
        nearest_feasible_(nearest) {}

  // A value shown as given (a name, a wrong type, a number in its own format); value() is
  // `value` (NaN when it is not a number).
  InvalidArgument(std::string parameter, const std::string& shown_value, std::string bound,
                  double value = NAN, double nearest = NAN)
      : std::invalid_argument(parameter + " = " + shown_value + " is invalid: " + bound),
        parameter_(std::move(parameter)), value_(value), bound_(std::move(bound)),
        nearest_feasible_(nearest) {}

  const std::string& parameter() const { return parameter_; }
  double value() const { return value_; }
  const std::string& bound() const { return bound_; }
  // The nearest value of `parameter` that would be feasible, NaN when there is none.
  double nearest_feasible() const { return nearest_feasible_; }

  static std::string format(const std::string& parameter, double value, const std::string& bound) {
    std::ostringstream os;
    os.precision(10);
    os << parameter << " = " << value << " is invalid: " << bound;
    return os.str();
  }

 private:
  std::string parameter_;
  double value_;
  std::string bound_;
  double nearest_feasible_;
};

// Shared checks; they throw InvalidArgument.
inline std::string number(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}
inline void require_finite(const std::string& name, double v) {
  if (!std::isfinite(v)) throw InvalidArgument(name, v, "must be a finite number");
}
inline void require_positive(const std::string& name, double v) {
  require_finite(name, v);
  if (!(v > 0)) throw InvalidArgument(name, v, "must be > 0");
}
inline void require_non_negative(const std::string& name, double v) {
  require_finite(name, v);
  if (v < 0) throw InvalidArgument(name, v, "must be >= 0");
}
inline void require_in_range(const std::string& name, double v, double lo, double hi) {
  require_finite(name, v);
  if (v < lo || v > hi)
    throw InvalidArgument(name, v, "must be within [" + number(lo) + ", " + number(hi) + "]",
                          v < lo ? lo : hi);
}
inline void require_at_most(const std::string& name, double v, double hi) {
  require_finite(name, v);
  if (v > hi) throw InvalidArgument(name, v, "must be <= " + number(hi), hi);
}
inline void require_at_least(const std::string& name, double v, double lo) {
  require_finite(name, v);
  if (v < lo) throw InvalidArgument(name, v, "must be >= " + number(lo), lo);
}

}  // namespace erfinv_stage
