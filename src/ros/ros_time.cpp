#include "erfinv_stage/ros/ros_time.hpp"

#include <cmath>
#include <cstdint>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

ros::Duration to_ros_duration(double seconds, const std::string& name) {
  require_in_range(name, seconds, kRosDurationMin, kRosDurationMax);
  return ros::Duration(seconds);
}

ros::Time ros_time_at(const ros::Time& base, double offset, const std::string& name) {
  require_finite(name, offset);
  const double t = base.toSec() + offset;
  if (!(t >= 0.0 && t <= kRosTimeMax))
    throw InvalidArgument(name, offset,
                          "puts the time at " + number(t) + " s, outside ros::Time's [0, " +
                              number(kRosTimeMax) + "] s (base " + number(base.toSec()) + " s)");
  // Exact nanoseconds where the double allows it: the base's own count plus the offset's.
  const std::int64_t ns = static_cast<std::int64_t>(base.toNSec()) + std::llround(offset * 1e9);
  ros::Time out;
  out.fromNSec(static_cast<std::uint64_t>(ns < 0 ? 0 : ns));
  return out;
}

double seconds_between(const ros::Time& a, const ros::Time& b) {
  return static_cast<double>(static_cast<std::int64_t>(a.toNSec() - b.toNSec())) * 1e-9;
}

}  // namespace erfinv_stage
