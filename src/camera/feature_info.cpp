#include "erfinv_stage/camera/feature_info.hpp"

#include <algorithm>

#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

namespace {

const char* kind_name(FeatureInfo::Kind k) {
  switch (k) {
    case FeatureInfo::Kind::kMissing: return "missing";
    case FeatureInfo::Kind::kEnumeration: return "an enumeration";
    case FeatureInfo::Kind::kInteger: return "an integer";
    case FeatureInfo::Kind::kFloat: return "a float";
    case FeatureInfo::Kind::kBoolean: return "a boolean";
    case FeatureInfo::Kind::kCommand: return "a command";
    case FeatureInfo::Kind::kString: return "a string";
    case FeatureInfo::Kind::kOther: break;
  }
  return "of another kind";
}

[[noreturn]] void refuse(const FeatureInfo& f, const std::string& shown, const std::string& why,
                         double value = NAN, double nearest = NAN) {
  throw InvalidArgument("camera feature " + f.name, shown, why, value, nearest);
}

// Missing, read-only or of the wrong kind: nothing the value can fix.
void require_writable(const FeatureInfo& f, const std::string& shown,
                      std::initializer_list<FeatureInfo::Kind> kinds, double value = NAN) {
  if (f.kind == FeatureInfo::Kind::kMissing)
    refuse(f, shown, "the camera has no feature " + f.name, value);
  if (std::find(kinds.begin(), kinds.end(), f.kind) == kinds.end())
    refuse(f, shown, "the camera's " + f.name + " is " + kind_name(f.kind) + " (" +
                         describe_allowed(f) + ")", value);
  if (!f.writable)
    refuse(f, shown, "the camera's " + f.name + " is not writable now (" + describe_allowed(f) + ")",
           value);
}

std::string range(const FeatureInfo& f) {
  std::string s = "[" + number(f.min) + ", " + number(f.max) + "]";
  if (!f.unit.empty()) s += " " + f.unit;
  if (f.kind == FeatureInfo::Kind::kInteger && std::isfinite(f.increment) && f.increment > 1)
    s += " in steps of " + number(f.increment);
  return s;
}

}  // namespace

std::string describe_allowed(const FeatureInfo& f) {
  switch (f.kind) {
    case FeatureInfo::Kind::kMissing: return "no feature " + f.name;
    case FeatureInfo::Kind::kEnumeration: {
      if (f.entries.empty()) return "no entry available now";
      std::string s = "one of ";
      for (std::size_t i = 0; i < f.entries.size(); ++i) s += (i ? ", " : "") + f.entries[i];
      return s;
    }
    case FeatureInfo::Kind::kInteger:
    case FeatureInfo::Kind::kFloat: return range(f);
    default: return std::string(kind_name(f.kind));
  }
}

void check_enumeration(const FeatureInfo& f, const std::string& value) {
  const std::string shown = "'" + value + "'";
  require_writable(f, shown, {FeatureInfo::Kind::kEnumeration});
  if (std::find(f.entries.begin(), f.entries.end(), value) == f.entries.end())
    refuse(f, shown, "the camera allows " + describe_allowed(f));
}

void check_integer(const FeatureInfo& f, std::int64_t value) {
  const double v = static_cast<double>(value);
  require_writable(f, std::to_string(value), {FeatureInfo::Kind::kInteger}, v);
  if (v < f.min || v > f.max)
    refuse(f, std::to_string(value), "the camera allows " + range(f), v, v < f.min ? f.min : f.max);
  const double inc = std::isfinite(f.increment) && f.increment > 1 ? f.increment : 1;
  const double steps = (v - f.min) / inc;
  if (steps != std::floor(steps))
    refuse(f, std::to_string(value), "the camera allows " + range(f), v,
           f.min + std::round(steps) * inc);
}

void check_float(const FeatureInfo& f, double value) {
  require_finite("camera feature " + f.name, value);
  require_writable(f, number(value), {FeatureInfo::Kind::kFloat}, value);
  if (value < f.min || value > f.max)
    refuse(f, number(value), "the camera allows " + range(f), value, value < f.min ? f.min : f.max);
}

void check_number(const FeatureInfo& f, double value) {
  require_finite("camera feature " + f.name, value);
  if (f.kind == FeatureInfo::Kind::kInteger) {
    if (value != std::round(value))
      refuse(f, number(value), "the camera's " + f.name + " is an integer (" + range(f) + ")", value,
             std::round(value));
    check_integer(f, static_cast<std::int64_t>(value));
    return;
  }
  check_float(f, value);
}

}  // namespace erfinv_stage
