#include "erfinv_stage/ros/params.hpp"

#include <XmlRpcValue.h>

#include <cmath>
#include <limits>
#include <sstream>

namespace erfinv_stage {
namespace params {

namespace {

std::string type_name(const XmlRpc::XmlRpcValue& v) {
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean: return "a boolean";
    case XmlRpc::XmlRpcValue::TypeInt: return "an integer";
    case XmlRpc::XmlRpcValue::TypeDouble: return "a number";
    case XmlRpc::XmlRpcValue::TypeString: return "a string";
    case XmlRpc::XmlRpcValue::TypeDateTime: return "a date";
    case XmlRpc::XmlRpcValue::TypeBase64: return "binary data";
    case XmlRpc::XmlRpcValue::TypeArray: return "a list";
    case XmlRpc::XmlRpcValue::TypeStruct: return "a dictionary";
    default: return "an invalid value";
  }
}

std::string shown(const XmlRpc::XmlRpcValue& v) {
  XmlRpc::XmlRpcValue copy = v;
  std::ostringstream os;
  if (copy.getType() == XmlRpc::XmlRpcValue::TypeString)
    os << "'" << static_cast<std::string&>(copy) << "'";
  else
    copy.write(os);
  return os.str() + " (" + type_name(v) + ")";
}

// The server's value, or nothing (and the default written back) when the parameter is unset.
bool lookup(const ros::NodeHandle& nh, const std::string& name, XmlRpc::XmlRpcValue& value) {
  return nh.getParam(name, value);
}

// Numbers: TypeDouble or TypeInt. Anything else is a clear error rather than a silent default.
double read_number(const ros::NodeHandle& nh, const std::string& name, double default_value,
                   bool* found) {
  XmlRpc::XmlRpcValue v;
  *found = lookup(nh, name, v);
  if (!*found) return default_value;
  if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble) return static_cast<double>(v);
  if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) return static_cast<int>(v);
  throw InvalidArgument(nh.resolveName(name), shown(v), "must be a number");
}

// Run a core check against the fully resolved name, so the message names the ROS parameter.
template <typename Check>
double checked(const ros::NodeHandle& nh, const std::string& name, double default_value,
               Check check) {
  bool found = false;
  const double v = read_number(nh, name, default_value, &found);
  const std::string full = nh.resolveName(name);
  check(full, v);
  if (!found) nh.setParam(name, v);
  return v;
}

}  // namespace

double get_double(const ros::NodeHandle& nh, const std::string& name, double default_value) {
  return checked(nh, name, default_value, [](const std::string& n, double v) { require_finite(n, v); });
}

double get_positive(const ros::NodeHandle& nh, const std::string& name, double default_value) {
  return checked(nh, name, default_value,
                 [](const std::string& n, double v) { require_positive(n, v); });
}

double get_non_negative(const ros::NodeHandle& nh, const std::string& name, double default_value) {
  return checked(nh, name, default_value,
                 [](const std::string& n, double v) { require_non_negative(n, v); });
}

double get_in_range(const ros::NodeHandle& nh, const std::string& name, double default_value,
                    double lo, double hi) {
  return checked(nh, name, default_value,
                 [lo, hi](const std::string& n, double v) { require_in_range(n, v, lo, hi); });
}

double get_double_or_inf(const ros::NodeHandle& nh, const std::string& name, double default_value) {
  return checked(nh, name, default_value, [](const std::string& n, double v) {
    if (std::isnan(v)) throw InvalidArgument(n, v, "must be a number (+-inf allowed)");
  });
}

int get_int_in_range(const ros::NodeHandle& nh, const std::string& name, int default_value, int lo,
                     int hi) {
  XmlRpc::XmlRpcValue v;
  const std::string full = nh.resolveName(name);
  int value = default_value;
  const bool found = lookup(nh, name, v);
  if (found) {
    if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) {
      value = static_cast<int>(v);
    } else if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble &&
               static_cast<double>(v) == std::floor(static_cast<double>(v)) &&
               std::abs(static_cast<double>(v)) < 1e9) {
      value = static_cast<int>(static_cast<double>(v));
    } else {
      throw InvalidArgument(full, shown(v), "must be an integer");
    }
  }
  require_in_range(full, value, lo, hi);
  if (!found) nh.setParam(name, value);
  return value;
}

bool get_bool(const ros::NodeHandle& nh, const std::string& name, bool default_value) {
  XmlRpc::XmlRpcValue v;
  if (!lookup(nh, name, v)) {
    nh.setParam(name, default_value);
    return default_value;
  }
  if (v.getType() != XmlRpc::XmlRpcValue::TypeBoolean)
    throw InvalidArgument(nh.resolveName(name), shown(v), "must be true or false");
  return static_cast<bool>(v);
}

std::string get_string(const ros::NodeHandle& nh, const std::string& name,
                       const std::string& default_value) {
  XmlRpc::XmlRpcValue v;
  std::string value = default_value;
  const bool found = lookup(nh, name, v);
  if (found) {
    if (v.getType() != XmlRpc::XmlRpcValue::TypeString)
      throw InvalidArgument(nh.resolveName(name), shown(v), "must be a string");
    value = static_cast<std::string>(v);
  }
  if (value.empty()) throw InvalidArgument(nh.resolveName(name), "''", "must not be empty");
  if (!found) nh.setParam(name, value);
  return value;
}

std::string get_one_of(const ros::NodeHandle& nh, const std::string& name,
                       const std::string& default_value, const std::vector<std::string>& allowed) {
  const std::string value = get_string(nh, name, default_value);
  for (const std::string& a : allowed)
    if (a == value) return value;
  std::string list;
  for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
  throw InvalidArgument(nh.resolveName(name), "'" + value + "'", "must be one of " + list);
}

}  // namespace params

StageConfig default_stage_config() {
  StageConfig c;
  c.limits.travel_min = 0.0;
  c.limits.travel_max = 120.0;
  c.limits.v_max = 250.0;
  c.limits.a_max = 20000.0;
  c.limits.j_max = 0.0;
  return c;
}

StageLimits load_stage_limits(const ros::NodeHandle& nh) {
  const StageLimits d = default_stage_config().limits;
  StageLimits l;
  l.travel_min = params::get_double_or_inf(nh, "travel_min", d.travel_min);
  l.travel_max = params::get_double_or_inf(nh, "travel_max", d.travel_max);
  if (l.travel_min == 0.0 && l.travel_max == 0.0) {
    // Same rule as the StageLimits message: both 0 = no travel limit.
    l.travel_min = -std::numeric_limits<double>::infinity();
    l.travel_max = std::numeric_limits<double>::infinity();
  } else if (!(l.travel_min < l.travel_max)) {
    throw InvalidArgument(nh.resolveName("travel_min"), l.travel_min,
                          "must be < " + nh.resolveName("travel_max") + " = " +
                              number(l.travel_max) + " (both 0: no travel limit)");
  }
  l.v_max = params::get_non_negative(nh, "v_max", d.v_max);
  l.a_max = params::get_non_negative(nh, "a_max", d.a_max);
  l.j_max = params::get_non_negative(nh, "j_max", d.j_max);
  return l;
}

StageConfig load_stage_config(const ros::NodeHandle& nh) {
  StageConfig c = default_stage_config();
  c.limits = load_stage_limits(nh);
  const int dir = params::get_int_in_range(nh, "axis_direction", c.axis_direction, -1, 1);
  if (dir == 0)
    throw InvalidArgument(nh.resolveName("axis_direction"), dir, "must be +1 or -1");
  c.axis_direction = dir;
  c.frames.stage_base = params::get_string(nh, "frame_stage_base", c.frames.stage_base);
  c.frames.carriage = params::get_string(nh, "frame_carriage", c.frames.carriage);
  c.frames.camera = params::get_string(nh, "frame_camera", c.frames.camera);
  return c;
}

RestoreOptions load_restore_options(const ros::NodeHandle& nh) {
  RestoreOptions o;
  o.iterations = params::get_int_in_range(nh, "iterations", o.iterations, 1, kMaxRestoreIterations);
  o.boundary = parse_rl_boundary(params::get_one_of(nh, "boundary", to_string(o.boundary),
                                                    {"zero", "symmetric", "periodic", "taper"}));
  o.damping = params::get_in_range(nh, "damping", o.damping, 0.0, kMaxRestoreDamping);
  o.accelerate = params::get_bool(nh, "accelerate", o.accelerate);
  o.init = parse_rl_init(params::get_one_of(nh, "init", to_string(o.init), {"constant", "observed"}));
  o.threads = params::get_int_in_range(nh, "threads", o.threads, 0, kMaxRestoreThreads);
  return o;
}

}  // namespace erfinv_stage
