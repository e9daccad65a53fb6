// The one checked conversion between the core's seconds (double) and ros::Time / ros::Duration.
// roscpp's own operators throw a bare std::runtime_error ("Duration is out of dual 32-bit
// range") for a value past their range; a message field like t = 1e300 must instead be refused
// with an error naming the field, its value and the bound (InvalidArgument).
#pragma once

#include <ros/time.h>

#include <string>

namespace erfinv_stage {

// ros::Duration's range, s: a signed 32-bit second count.
constexpr double kRosDurationMin = -2147483648.0;
constexpr double kRosDurationMax = 2147483647.0;
// ros::Time's range, s: an unsigned 32-bit second count.
constexpr double kRosTimeMax = 4294967295.0;

// `seconds` as a ros::Duration. Throws InvalidArgument naming `name` unless finite and within
// [kRosDurationMin, kRosDurationMax].
ros::Duration to_ros_duration(double seconds, const std::string& name);
// base + offset as a ros::Time. Throws InvalidArgument naming `name` (the offset's field) unless
// the offset is finite and the sum lies within [0, kRosTimeMax] s.
ros::Time ros_time_at(const ros::Time& base, double offset, const std::string& name);
// (a - b) in seconds; never throws (ros::Time's own difference does beyond 68 years).
double seconds_between(const ros::Time& a, const ros::Time& b);

}  // namespace erfinv_stage
